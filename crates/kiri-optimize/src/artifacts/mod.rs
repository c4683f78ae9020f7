//! Files a design run hands back: the true-scale cut pattern, the report and its pictures.
