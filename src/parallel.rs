//! Independent jobs on a few threads: the bench's seeds and a simulated study's flights. Each
//! job is deterministic on its own, so the results do not depend on the thread count; they
//! come back in the jobs' order.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The number of cores, the default worker count (1 when it cannot be told).
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Runs `job` on every item on up to `threads` threads and hands each result to `consume` in
/// the items' order, as soon as it and every earlier one are done: only the results that
/// finished ahead of their turn are held (about one per thread while the jobs take similar
/// times; more behind one slow job), not one per item. `consume` runs under a lock, on whichever worker completed the
/// run of ready results.
pub fn for_each_in_order<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    job: impl Fn(&T) -> R + Sync,
    consume: impl FnMut(usize, R) + Send,
) {
    struct Pending<R, C> {
        ready: std::collections::BTreeMap<usize, R>,
        next: usize,
        consume: C,
    }
    let next_item = AtomicUsize::new(0);
    let pending = Mutex::new(Pending {
        ready: std::collections::BTreeMap::new(),
        next: 0,
        consume,
    });
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next_item.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { break };
                    let r = job(item);
                    let mut p = pending.lock().unwrap_or_else(|e| e.into_inner());
                    p.ready.insert(i, r);
                    loop {
                        let n = p.next;
                        let Some(r) = p.ready.remove(&n) else { break };
                        (p.consume)(n, r);
                        p.next += 1;
                    }
                }
            });
        }
    });
}

/// Runs `job` on every item on up to `threads` threads (each takes the next item when it is
/// free) and returns the results in the items' order. `on_done(n)` is called after each job
/// with the number finished so far (for a progress bar).
pub fn map_in_order<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    job: impl Fn(&T) -> R + Sync,
    on_done: impl Fn(usize) + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results = Mutex::new(Vec::with_capacity(items.len()));
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { break };
                    let r = job(item);
                    results
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push((i, r));
                    on_done(done.fetch_add(1, Ordering::Relaxed) + 1);
                }
            });
        }
    });
    let mut v = results.into_inner().unwrap_or_else(|e| e.into_inner());
    v.sort_by_key(|(i, _)| *i);
    v.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_whatever_the_thread_count() {
        let items: Vec<u64> = (0..37).collect();
        for threads in [1, 2, 5, 64] {
            let count = AtomicUsize::new(0);
            let out = map_in_order(
                &items,
                threads,
                |x| x * x,
                |_| {
                    count.fetch_add(1, Ordering::Relaxed);
                },
            );
            assert_eq!(out, items.iter().map(|x| x * x).collect::<Vec<_>>());
            assert_eq!(count.load(Ordering::Relaxed), items.len());
        }
        assert!(map_in_order(&[] as &[u8], 4, |x| *x, |_| {}).is_empty());
        for threads in [1, 3, 8] {
            let items: Vec<u64> = (0..57).collect();
            let mut seen = Vec::new();
            for_each_in_order(&items, threads, |x| x * 3, |i, r| seen.push((i, r)));
            let want: Vec<(usize, u64)> = items.iter().map(|&x| (x as usize, x * 3)).collect();
            assert_eq!(seen, want, "{threads} threads");
        }
    }
}
