//! Parallel map over independent jobs, longest first: every worker takes the next job from
//! one queue ordered by estimated cost (largest first), so a few expensive jobs do not all
//! land on one thread as rayon's halving split would put them. Each job's result depends on
//! its input only, so the output is the same for any thread count.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `f` applied to every item, in parallel on the current rayon pool, started in descending
/// order of `cost`; results in the items' order.
pub fn map_longest_first<T, R, F>(items: Vec<T>, cost: impl Fn(&T) -> f64, f: F) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(T) -> R + Sync,
{
    let n = items.len();
    let mut order: Vec<usize> = (0..n).collect();
    let costs: Vec<f64> = items.iter().map(&cost).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let slots: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let results: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let workers = rayon::current_num_threads().min(n).max(1);
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = order.get(k) else { break };
                let item = slots[i].lock().ok().and_then(|mut g| g.take());
                if let Some(item) = item {
                    let r = f(item);
                    if let Ok(mut g) = results[i].lock() {
                        *g = Some(r);
                    }
                }
            });
        }
    });
    results
        .into_iter()
        .map(|m| {
            m.into_inner()
                .ok()
                .flatten()
                .expect("every job ran exactly once")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_items_order_for_any_thread_count() {
        let items: Vec<u64> = (0..37).collect();
        let serial: Vec<u64> = items.iter().map(|v| v * v + 1).collect();
        for threads in [1, 2, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool
                .install(|| map_longest_first(items.clone(), |&v| (v % 7) as f64, |v| v * v + 1));
            assert_eq!(got, serial, "threads = {threads}");
        }
    }
}
