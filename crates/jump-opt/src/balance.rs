//! Evaluating a batch of independent, unevenly costly items on a rayon pool with one item per
//! scheduling step, so no thread sits idle while another still holds a queue of unstarted work.
//!
//! `rayon`'s `par_iter` splits a batch into a few contiguous chunks per thread (its adaptive
//! splitter stops halving at about `threads` pieces unless work is stolen) and runs each chunk
//! sequentially. When the costs vary a lot, as rollouts do within a CMA-ES generation (a fall
//! ends early, a jump runs to its landing), the generation ends with one thread working through
//! its last chunk while the others wait. [`map_balanced`] instead runs one worker per pool
//! thread ([`rayon::ThreadPool::broadcast`]), and each worker takes the next unstarted item from
//! a shared atomic cursor over `order` until none is left: the tail of a batch is at most one
//! item long per thread.
//!
//! The results come back in item order, so they do not depend on the thread count, on `order`
//! or on which thread ran which item; only the wall time does.

use std::sync::atomic::{AtomicUsize, Ordering};

/// `f(i, &items[i])` for every `i`, evaluated on `pool` one item at a time in the order of
/// `order` (a permutation of `0..items.len()`: put the expected longest items first), and
/// returned in item order.
///
/// A panic in `f` is re-raised on the calling thread once the workers have stopped.
///
/// # Panics
///
/// If `order` is not a permutation of `0..items.len()`.
pub fn map_balanced<T, R, F>(pool: &rayon::ThreadPool, items: &[T], order: &[usize], f: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(usize, &T) -> R + Sync,
{
    assert!(
        is_permutation(order, items.len()),
        "order is not a permutation of the items"
    );
    let cursor = AtomicUsize::new(0);
    let per_worker: Vec<Vec<(usize, R)>> = pool.broadcast(|_| {
        let mut done = Vec::new();
        loop {
            let k = cursor.fetch_add(1, Ordering::Relaxed);
            let Some(&i) = order.get(k) else { break };
            done.push((i, f(i, &items[i])));
        }
        done
    });
    let mut slots: Vec<Option<R>> = std::iter::repeat_with(|| None).take(items.len()).collect();
    for (i, r) in per_worker.into_iter().flatten() {
        slots[i] = Some(r);
    }
    slots
        .into_iter()
        .map(|r| r.expect("the cursor hands out every index exactly once"))
        .collect()
}

fn is_permutation(order: &[usize], n: usize) -> bool {
    let mut seen = vec![false; n];
    order.len() == n
        && order
            .iter()
            .all(|&i| i < n && !std::mem::replace(&mut seen[i], true))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    #[test]
    fn results_in_item_order_for_any_threads_and_order() {
        let items: Vec<u64> = (0..37).map(|k| k * 7 + 3).collect();
        let expect: Vec<u64> = items.iter().enumerate().map(|(i, v)| v * v + i as u64).collect();
        let reversed: Vec<usize> = (0..items.len()).rev().collect();
        let forward: Vec<usize> = (0..items.len()).collect();
        for threads in [1, 2, 3, 5] {
            for order in [&forward, &reversed] {
                let got = map_balanced(&pool(threads), &items, order, |i, v| v * v + i as u64);
                assert_eq!(got, expect, "threads {threads}");
            }
        }
    }

    #[test]
    fn one_thread_runs_items_in_the_given_order() {
        let items = [10, 20, 30, 40];
        let order = [2, 0, 3, 1];
        let seen = Mutex::new(Vec::new());
        map_balanced(&pool(1), &items, &order, |i, _| seen.lock().unwrap().push(i));
        assert_eq!(seen.into_inner().unwrap(), order);
    }

    #[test]
    #[should_panic(expected = "not a permutation")]
    fn rejects_an_order_that_repeats_an_item() {
        map_balanced(&pool(1), &[1, 2], &[0, 0], |_, v| *v);
    }

    #[test]
    fn empty_batch() {
        let got: Vec<i32> = map_balanced(&pool(2), &[] as &[i32], &[], |_, v| *v);
        assert!(got.is_empty());
    }
}
