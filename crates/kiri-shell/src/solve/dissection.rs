//! Fill-reducing ordering of the node graph by nested dissection with minimum-cut
//! separators.
//!
//! The nodes (vertices and edges with free DOFs) carry a position in the reference plane.
//! A set of nodes is cut across its x or its y extent: the vertices in the middle
//! [`BAND`] of the set's weight along that axis form a band, and the lightest vertex
//! separator inside the band between the two ends is a minimum cut of the node-split
//! network (each band vertex an arc of capacity its weight, graph edges unbounded;
//! Dinic's algorithm). The mesh edges then follow their vertices (the separator takes
//! those with vertex neighbours on both sides). Of the two axes the lighter separator is
//! kept; both halves are dissected in turn and the separator is numbered after them, down
//! to sets of at most `leaf_nodes` nodes, which keep their x order. A straight cut's
//! separator zigzags across the mesh; the band lets the cut follow the mesh's own lines,
//! which gives a sparser factor than approximate minimum degree on large meshes.

use super::sparse_pattern::NodePattern;

/// Share of a set's vertex weight, centred on its median along the cut axis, in which the
/// separator is sought (the halves keep at least (1 − BAND)/2 each).
const BAND: f64 = 0.2;

/// Sets whose longer extent is within this factor of the shorter are cut across both
/// axes (the lighter separator kept), longer ones across the longer extent only.
const SQUARE: f64 = 1.2;

/// Capacity of the arcs a cut may not take (graph edges, source and sink links): beyond
/// any sum of node weights.
const UNBOUNDED: i64 = i64::MAX / 4;

/// Nested-dissection order of the nodes of `nodes` (`perm[new] = old`), splitting sets of
/// more than `leaf_nodes` nodes.
pub fn nested_dissection(nodes: &NodePattern, leaf_nodes: usize) -> Vec<usize> {
    let nn = nodes.n();
    let mut state = Dissection::new(nodes);
    let mut stack = vec![Task::Split(sorted_by_axes(nodes))];
    // Post-order: a split pushes its separator, then the right and the left half, so the
    // left half is numbered first, then the right, then the separator.
    while let Some(task) = stack.pop() {
        match task {
            Task::Emit(sep) => state.order.extend(sep),
            Task::Split(set) if set[0].len() <= leaf_nodes.max(1) => {
                state.order.extend_from_slice(&set[0]);
            }
            Task::Split(set) => {
                let (left, right, sep) = state.split(set);
                stack.push(Task::Emit(sep));
                stack.push(Task::Split(right));
                stack.push(Task::Split(left));
            }
        }
    }
    debug_assert_eq!(state.order.len(), nn);
    state.order
}

/// All nodes sorted by x and by y (ties by index).
fn sorted_by_axes(nodes: &NodePattern) -> SortedSet {
    [0, 1].map(|a| {
        let mut v: Vec<usize> = (0..nodes.n()).collect();
        v.sort_unstable_by(|&p, &q| {
            nodes.position[p][a]
                .total_cmp(&nodes.position[q][a])
                .then(p.cmp(&q))
        });
        v
    })
}

/// A pending piece of work of the dissection.
enum Task {
    /// Order this set of nodes (given sorted by x and by y).
    Split([Vec<usize>; 2]),
    /// Append this separator to the order.
    Emit(Vec<usize>),
}

/// A set's nodes sorted by x and by y.
type SortedSet = [Vec<usize>; 2];

/// The graph in symmetric adjacency form with the scratch the splits share.
struct Dissection<'a> {
    nodes: &'a NodePattern,
    /// Adjacency (both directions, no self loops): `adj[adj_ptr[k]..adj_ptr[k + 1]]`.
    adj_ptr: Vec<usize>,
    adj: Vec<usize>,
    /// The vertex neighbours alone: `vadj[vadj_ptr[k]..vadj_ptr[k + 1]]`.
    vadj_ptr: Vec<usize>,
    vadj: Vec<usize>,
    /// Largest coordinate difference along x and y between adjacent vertices (mm).
    span: [f64; 2],
    /// Side of each node in the split under way (0: not in the set or undecided, 1: left,
    /// 2: right, 3: separator or band).
    side: Vec<u8>,
    /// Local index of each node in the current flow network (`usize::MAX`: none).
    local: Vec<usize>,
    order: Vec<usize>,
}

impl<'a> Dissection<'a> {
    fn new(nodes: &'a NodePattern) -> Dissection<'a> {
        let nn = nodes.n();
        let mut count = vec![0usize; nn];
        for c in 0..nn {
            for &r in &nodes.row_idx[nodes.col_ptr[c]..nodes.col_ptr[c + 1]] {
                if r != c {
                    count[r] += 1;
                    count[c] += 1;
                }
            }
        }
        let mut adj_ptr = Vec::with_capacity(nn + 1);
        let mut total = 0;
        for &k in &count {
            adj_ptr.push(total);
            total += k;
        }
        adj_ptr.push(total);
        let mut fill = adj_ptr.clone();
        let mut adj = vec![0usize; total];
        for c in 0..nn {
            for &r in &nodes.row_idx[nodes.col_ptr[c]..nodes.col_ptr[c + 1]] {
                if r != c {
                    adj[fill[c]] = r;
                    fill[c] += 1;
                    adj[fill[r]] = c;
                    fill[r] += 1;
                }
            }
        }
        let mut vadj_ptr = Vec::with_capacity(nn + 1);
        let mut vadj = Vec::new();
        let mut span = [0.0f64; 2];
        for k in 0..nn {
            vadj_ptr.push(vadj.len());
            for &u in &adj[adj_ptr[k]..adj_ptr[k + 1]] {
                if nodes.vertex[u] {
                    vadj.push(u);
                    if nodes.vertex[k] {
                        for (a, s) in span.iter_mut().enumerate() {
                            *s = s.max((nodes.position[u][a] - nodes.position[k][a]).abs());
                        }
                    }
                }
            }
        }
        vadj_ptr.push(vadj.len());
        Dissection {
            nodes,
            adj_ptr,
            adj,
            vadj_ptr,
            vadj,
            span,
            side: vec![0; nn],
            local: vec![usize::MAX; nn],
            order: Vec::with_capacity(nn),
        }
    }

    fn neighbours(&self, k: usize) -> &[usize] {
        &self.adj[self.adj_ptr[k]..self.adj_ptr[k + 1]]
    }

    fn vertex_neighbours(&self, k: usize) -> &[usize] {
        &self.vadj[self.vadj_ptr[k]..self.vadj_ptr[k + 1]]
    }

    fn weight(&self, k: usize) -> usize {
        self.nodes.dof_ptr[k + 1] - self.nodes.dof_ptr[k]
    }

    /// Splits `set` into (left, right, separator), left and right not adjacent, the
    /// halves sorted by x and by y like `set`.
    fn split(&mut self, set: SortedSet) -> (SortedSet, SortedSet, Vec<usize>) {
        let pos = &self.nodes.position;
        let extent = |a: usize| pos[*set[a].last().unwrap()][a] - pos[set[a][0]][a];
        let longer = usize::from(extent(1) > extent(0));
        // The cut across the longer extent, kept (sides saved) unless the other is lighter.
        let first = self.band_cut(&set[longer], longer);
        let saved: Vec<u8> = set[0].iter().map(|&k| self.side[k]).collect();
        for &k in &set[0] {
            self.side[k] = 0;
        }
        let second = if extent(longer) < SQUARE * extent(1 - longer) {
            self.band_cut(&set[1 - longer], 1 - longer)
        } else {
            None
        };
        let keep_first = match (first, second) {
            (Some(w1), Some(w2)) => w1 <= w2,
            (first, _) => first.is_some(),
        };
        if keep_first {
            for (&k, &s) in set[0].iter().zip(&saved) {
                self.side[k] = s;
            }
        }
        if first.is_some() || second.is_some() {
            self.edges_follow(&set[0]);
        } else {
            for &k in &set[0] {
                self.side[k] = 0;
            }
            self.median_cover(&set[longer]);
        }
        self.partition(set)
    }

    /// The left, right (both sorted by x and by y like `set`) and separator nodes of
    /// `set` by `side`, which is cleared.
    fn partition(&mut self, set: SortedSet) -> (SortedSet, SortedSet, Vec<usize>) {
        let mut left: SortedSet = [Vec::new(), Vec::new()];
        let mut right: SortedSet = [Vec::new(), Vec::new()];
        let mut sep = Vec::new();
        for (a, list) in set.iter().enumerate() {
            for &k in list {
                match self.side[k] {
                    1 => left[a].push(k),
                    2 => right[a].push(k),
                    _ if a == 0 => sep.push(k),
                    _ => {}
                }
            }
        }
        for &k in &set[0] {
            self.side[k] = 0;
        }
        (left, right, sep)
    }

    /// Cuts the vertices of `sorted` (a set sorted along `axis`) through their middle
    /// band: leaves the vertices' sides (1, 2, 3) in `side` and returns the vertex
    /// separator's weight, or `None` (sides unspecified) when the band does not separate
    /// the two ends.
    fn band_cut(&mut self, sorted: &[usize], axis: usize) -> Option<usize> {
        // The cut is found on the set's vertices (a vertex weighs its DOFs plus one for
        // the edge a separator path takes along with it), then extended to the edges.
        let verts: Vec<usize> = sorted
            .iter()
            .copied()
            .filter(|&k| self.nodes.vertex[k])
            .collect();
        let dof_ptr = &self.nodes.dof_ptr;
        let vw = |k: usize| dof_ptr[k + 1] - dof_ptr[k] + 1;
        let total: usize = verts.iter().map(|&k| vw(k)).sum();
        let lo = ((1.0 - BAND) / 2.0 * total as f64) as usize;
        let hi = total - lo;
        let mut acc = 0;
        let (mut a, mut b) = (0, verts.len());
        for (i, &k) in verts.iter().enumerate() {
            if acc + vw(k) <= lo {
                a = i + 1;
            }
            acc += vw(k);
            if acc > hi {
                b = i;
                break;
            }
        }
        if a == 0 || b <= a || b >= verts.len() {
            return None;
        }
        for &k in &verts[..a] {
            self.side[k] = 1;
        }
        for &k in &verts[b..] {
            self.side[k] = 2;
        }
        let band = &verts[a..b];
        for (i, &k) in band.iter().enumerate() {
            self.side[k] = 3;
            self.local[k] = i;
        }
        // Only vertices within one adjacency span of the far end can touch it.
        let pos = &self.nodes.position;
        let reach = pos[verts[b]][axis] - self.span[axis];
        let touching = verts[..a]
            .iter()
            .rev()
            .take_while(|&&k| pos[k][axis] >= reach)
            .any(|&k| self.vertex_neighbours(k).iter().any(|&u| self.side[u] == 2));
        let cut = if touching {
            None
        } else {
            // Band vertex i: arc 2i → 2i + 1; source 2m, sink 2m + 1.
            let m = band.len();
            let (source, sink) = (2 * m, 2 * m + 1);
            let mut net = FlowNetwork::new(2 * m + 2);
            for (i, &k) in band.iter().enumerate() {
                net.add_arc(2 * i, 2 * i + 1, vw(k) as i64);
                let (mut from_source, mut to_sink) = (false, false);
                for &u in self.vertex_neighbours(k) {
                    match self.side[u] {
                        1 => from_source = true,
                        2 => to_sink = true,
                        3 => net.add_arc(2 * i + 1, 2 * self.local[u], UNBOUNDED),
                        _ => {}
                    }
                }
                if from_source {
                    net.add_arc(source, 2 * i, UNBOUNDED);
                }
                if to_sink {
                    net.add_arc(2 * i + 1, sink, UNBOUNDED);
                }
            }
            let reached = net.max_flow_reach(source, sink);
            let mut weight = 0;
            for (i, &k) in band.iter().enumerate() {
                self.side[k] = match (reached[2 * i], reached[2 * i + 1]) {
                    (true, true) => 1,
                    (true, false) => {
                        weight += vw(k);
                        3
                    }
                    _ => 2,
                };
            }
            Some(weight)
        };
        for &k in band {
            self.local[k] = usize::MAX;
        }
        cut
    }

    /// Gives the edges of `set` the side of their vertex neighbours (the separator where
    /// those lie on both sides or only in the separator, or where an edge of the other
    /// side is adjacent).
    fn edges_follow(&mut self, set: &[usize]) {
        // An edge of one side can only neighbour an edge of the other through a face whose
        // three vertices are all in the separator or outside the set (in an enclosing
        // separator), so only edges with three or more such vertices around them are
        // checked for that.
        let mut doubtful = Vec::new();
        for &e in set.iter().filter(|&&k| !self.nodes.vertex[k]) {
            let (mut l, mut r, mut between) = (false, false, 0);
            for &u in self.vertex_neighbours(e) {
                match self.side[u] {
                    1 => l = true,
                    2 => r = true,
                    _ => between += 1,
                }
            }
            // Edges are undecided (0) until here; an edge reads only vertex sides.
            self.side[e] = match (l, r) {
                (true, false) => 1,
                (false, true) => 2,
                _ => 3,
            };
            if between >= 3 && self.side[e] != 3 {
                doubtful.push(e);
            }
        }
        for e in doubtful {
            let s = self.side[e];
            if self.neighbours(e).iter().any(|&u| self.side[u] == 3 - s) {
                self.side[e] = 3;
            }
        }
    }

    /// Fallback for sets whose band does not separate: cuts `sorted` at its weighted
    /// median and takes as separator the minimum-weight vertex cover of the graph edges
    /// across it (a minimum cut: source → left boundary node → right boundary node →
    /// sink, the node arcs of capacity their weight); leaves the sides in `side`.
    fn median_cover(&mut self, sorted: &[usize]) {
        let total: usize = sorted.iter().map(|&k| self.weight(k)).sum();
        let mut acc = 0;
        let mut mid = sorted.len() / 2;
        for (i, &k) in sorted.iter().enumerate() {
            acc += self.weight(k);
            if 2 * acc >= total {
                mid = (i + 1).clamp(1, sorted.len() - 1);
                break;
            }
        }
        for (i, &k) in sorted.iter().enumerate() {
            self.side[k] = if i < mid { 1 } else { 2 };
        }
        let boundary: Vec<usize> = sorted
            .iter()
            .copied()
            .filter(|&k| {
                let other = 3 - self.side[k];
                self.neighbours(k).iter().any(|&j| self.side[j] == other)
            })
            .collect();
        for (i, &k) in boundary.iter().enumerate() {
            self.local[k] = i;
        }
        let nb = boundary.len();
        let (source, sink) = (nb, nb + 1);
        let mut net = FlowNetwork::new(nb + 2);
        for (i, &k) in boundary.iter().enumerate() {
            let w = self.weight(k) as i64;
            if self.side[k] == 1 {
                net.add_arc(source, i, w);
                for &j in self.neighbours(k) {
                    if self.side[j] == 2 {
                        net.add_arc(i, self.local[j], UNBOUNDED);
                    }
                }
            } else {
                net.add_arc(i, sink, w);
            }
        }
        let reached = net.max_flow_reach(source, sink);
        for (i, &k) in boundary.iter().enumerate() {
            if (self.side[k] == 1) != reached[i] {
                self.side[k] = 3;
            }
            self.local[k] = usize::MAX;
        }
    }
}

/// A flow network (paired residual arcs in flat arrays) for minimum cuts by Dinic's
/// algorithm.
struct FlowNetwork {
    first: Vec<usize>,
    next: Vec<usize>,
    to: Vec<usize>,
    cap: Vec<i64>,
}

impl FlowNetwork {
    fn new(n: usize) -> FlowNetwork {
        FlowNetwork {
            first: vec![usize::MAX; n],
            next: Vec::new(),
            to: Vec::new(),
            cap: Vec::new(),
        }
    }

    /// An arc `a → b` of capacity `c` and its residual twin (`e ^ 1`).
    fn add_arc(&mut self, a: usize, b: usize, c: i64) {
        for (x, y, c) in [(a, b, c), (b, a, 0)] {
            self.next.push(self.first[x]);
            self.first[x] = self.to.len();
            self.to.push(y);
            self.cap.push(c);
        }
    }

    /// Breadth-first levels from `source` over arcs with capacity left (`u32::MAX`:
    /// unreached).
    fn levels(&self, source: usize, level: &mut [u32], queue: &mut Vec<usize>) {
        level.iter_mut().for_each(|l| *l = u32::MAX);
        level[source] = 0;
        queue.clear();
        queue.push(source);
        let mut head = 0;
        while head < queue.len() {
            let a = queue[head];
            head += 1;
            let mut e = self.first[a];
            while e != usize::MAX {
                let b = self.to[e];
                if self.cap[e] > 0 && level[b] == u32::MAX {
                    level[b] = level[a] + 1;
                    queue.push(b);
                }
                e = self.next[e];
            }
        }
    }

    /// Saturates the network (Dinic: blocking flows on the level graph) and returns which
    /// nodes the source still reaches: the source side of a minimum cut.
    fn max_flow_reach(&mut self, source: usize, sink: usize) -> Vec<bool> {
        let n = self.first.len();
        let mut level = vec![u32::MAX; n];
        let mut queue = Vec::new();
        let mut current = vec![usize::MAX; n];
        let mut path: Vec<usize> = Vec::new();
        loop {
            self.levels(source, &mut level, &mut queue);
            if level[sink] == u32::MAX {
                return level.iter().map(|&l| l != u32::MAX).collect();
            }
            current.copy_from_slice(&self.first);
            // Depth-first augmenting paths along increasing levels, each arc tried once.
            path.clear();
            let mut a = source;
            loop {
                if a == sink {
                    let push = path.iter().map(|&e| self.cap[e]).min().unwrap_or(0);
                    for &e in &path {
                        self.cap[e] -= push;
                        self.cap[e ^ 1] += push;
                    }
                    // Resume from the tail of the first saturated arc.
                    let cut = path.iter().position(|&e| self.cap[e] == 0).unwrap_or(0);
                    path.truncate(cut);
                    a = if cut == 0 {
                        source
                    } else {
                        self.to[path[cut - 1]]
                    };
                    continue;
                }
                let mut advanced = false;
                while current[a] != usize::MAX {
                    let e = current[a];
                    if self.cap[e] > 0 && level[self.to[e]] == level[a] + 1 {
                        path.push(e);
                        a = self.to[e];
                        advanced = true;
                        break;
                    }
                    current[a] = self.next[e];
                }
                if !advanced {
                    if a == source {
                        break;
                    }
                    // Dead end: retreat and skip the arc that led here.
                    level[a] = u32::MAX;
                    let e = path.pop().expect("a path to retreat along");
                    a = self.to[e ^ 1];
                    current[a] = self.next[current[a]];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The node pattern of an `m × m` grid of single-DOF vertices with 4-neighbour
    /// adjacency, at integer positions.
    fn grid(m: usize) -> NodePattern {
        let n = m * m;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for c in 0..n {
            row_idx.push(c);
            if c % m + 1 < m {
                row_idx.push(c + 1);
            }
            if c + m < n {
                row_idx.push(c + m);
            }
            col_ptr.push(row_idx.len());
        }
        NodePattern {
            dof_ptr: (0..=n).collect(),
            col_ptr,
            row_idx,
            position: (0..n).map(|c| [(c % m) as f64, (c / m) as f64]).collect(),
            vertex: vec![true; n],
        }
    }

    /// The one-ring pattern of `targets/designs/{name}.json` on `edge_mm`, at load `load`.
    fn design_pattern(
        name: &str,
        edge_mm: f64,
        load: f64,
    ) -> crate::solve::sparse_pattern::SparsePattern {
        let (scene, shell) = crate::solve::sparse_pattern::tests::design_scene(name, edge_mm, load);
        crate::solve::sparse_pattern::tests::one_ring_pattern(&scene, &shell)
    }

    /// Splits the whole node set once; checks that no left node neighbours a right one
    /// and that the three parts cover every node once; returns (left, right, separator)
    /// weights.
    fn top_split(nodes: &NodePattern) -> (usize, usize, usize) {
        let mut state = Dissection::new(nodes);
        let nn = nodes.n();
        let (left, right, sep) = state.split(sorted_by_axes(nodes));
        let mut seen = vec![0u8; nn];
        for &k in &left[0] {
            seen[k] = 1;
        }
        for &k in &right[0] {
            assert_eq!(seen[k], 0);
            seen[k] = 2;
        }
        for &k in &sep {
            assert_eq!(seen[k], 0);
            seen[k] = 3;
        }
        assert!(seen.iter().all(|&s| s != 0), "a node in no part");
        for &k in &left[0] {
            assert!(
                state.neighbours(k).iter().all(|&u| seen[u] != 2),
                "left node {k} neighbours the right half"
            );
        }
        // The halves keep both sort orders.
        for half in [&left, &right] {
            assert_eq!(half[0].len(), half[1].len());
            for a in 0..2 {
                assert!(half[a]
                    .windows(2)
                    .all(|w| nodes.position[w[0]][a] <= nodes.position[w[1]][a]));
            }
        }
        let weight = |v: &[usize]| v.iter().map(|&k| state.weight(k)).sum::<usize>();
        (weight(&left[0]), weight(&right[0]), weight(&sep))
    }

    /// An m × m grid's lightest balanced vertex separator is one full column or row: m
    /// nodes (m vertex-disjoint paths cross any other cut, Menger), and the band's minimum
    /// cut finds exactly that, with each half holding at least (1 − BAND)/2 of the nodes.
    #[test]
    fn grid_separator_is_one_column() {
        for m in [12, 25, 40] {
            let (l, r, s) = top_split(&grid(m));
            assert_eq!(s, m, "m = {m}");
            let least = ((1.0 - BAND) / 2.0 * (m * m) as f64) as usize - m;
            assert!(l.min(r) >= least, "m = {m}: halves {l} and {r}");
        }
    }

    /// On the uniform disc's one-ring node graph (vertices and edges) the top separator is
    /// a mesh path across a diameter: 4 DOFs (a vertex and an edge) per mesh edge, 2R/h =
    /// 40 edges on a 1 mm mesh, 160 DOFs, where a straight cut's zigzag costs ~15% more:
    /// at most 1.1 × 160; the halves separate and keep 35% each; the whole ordering is a
    /// permutation of the nodes. The paper's kirigami disc (gaps through the rim, a cut
    /// pattern of ten sectors) separates too.
    #[test]
    fn disc_dissection_separates_and_is_a_permutation() {
        let pattern = design_pattern("uniform-disc", 1.0, 0.025);
        let nodes = &pattern.nodes;
        let (l, r, s) = top_split(nodes);
        assert!(s as f64 <= 1.1 * 160.0, "separator of {s} DOFs");
        assert!(
            l.min(r) as f64 >= 0.35 * (l + r + s) as f64,
            "halves {l}, {r}"
        );
        for (name, load) in [("uniform-disc", 0.025), ("paper-kirigami", 1.05)] {
            let pattern = design_pattern(name, 1.0, load);
            let nodes = &pattern.nodes;
            if name != "uniform-disc" {
                top_split(nodes);
            }
            let perm = nested_dissection(nodes, 16);
            let mut seen = vec![false; nodes.n()];
            for &k in &perm {
                assert!(!seen[k], "{name}: node {k} twice");
                seen[k] = true;
            }
            assert!(seen.iter().all(|&s| s), "{name}: a node left out");
        }
    }

    /// A small network worked by hand: s→a 4, s→b 3, a→t 2, b→t 5, a→b 1. The maximum
    /// flow is 6 (s→a→t 2, s→a→b→t 1, s→b→t 3), equal to the cut {s, a} | {b, t}
    /// (s→b 3 + a→t 2 + a→b 1), and that cut's source side is what the residual graph
    /// still reaches (s→a carries 3 of its 4).
    #[test]
    fn max_flow_cut_is_the_minimum() {
        // s=0, a=1, b=2, t=3: s→a 4, s→b 3, a→t 2, b→t 5, a→b 1.
        let mut net = FlowNetwork::new(4);
        net.add_arc(0, 1, 4);
        net.add_arc(0, 2, 3);
        net.add_arc(1, 3, 2);
        net.add_arc(2, 3, 5);
        net.add_arc(1, 2, 1);
        let reached = net.max_flow_reach(0, 3);
        assert_eq!(reached, vec![true, true, false, false]);
        let out_of_source: i64 = [0usize, 2].iter().map(|&e| net.cap[e ^ 1]).sum();
        assert_eq!(out_of_source, 6);
    }
}
