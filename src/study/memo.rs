//! The study's cache: results keyed by the inputs they were computed from, each computed once
//! and kept for the life of the study. An append-only list of [`OnceLock`] links, so that a
//! result handed out (`&V`) never moves and the cache is `Sync` without a lock held while a
//! result is computed: two threads asking for different keys compute in parallel; two asking
//! for the same key at once may both compute it, and the first stored is the one every caller
//! gets (the computations are deterministic: the same inputs give the same bits).
//!
//! The standard library has no concurrent append-only map that lends references; a `Mutex`
//! around a `Vec` would have to hand out clones, and the study's results (a whole control
//! design) are large.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

struct Node<K, V> {
    key: K,
    value: V,
    next: OnceLock<Box<Node<K, V>>>,
}

/// Results of one stage keyed by their inputs, and how many times the stage was computed.
pub(super) struct Memo<K, V> {
    head: OnceLock<Box<Node<K, V>>>,
    computed: AtomicUsize,
}

impl<K: PartialEq, V> Memo<K, V> {
    pub fn new() -> Self {
        Memo {
            head: OnceLock::new(),
            computed: AtomicUsize::new(0),
        }
    }

    fn nodes(&self) -> impl Iterator<Item = &Node<K, V>> {
        std::iter::successors(self.head.get().map(|b| &**b), |n| {
            n.next.get().map(|b| &**b)
        })
    }

    /// The result stored for `key`, if any.
    pub fn get(&self, key: &K) -> Option<&V> {
        self.nodes().find(|n| n.key == *key).map(|n| &n.value)
    }

    /// The first result stored, if any.
    pub fn first(&self) -> Option<(&K, &V)> {
        self.nodes().next().map(|n| (&n.key, &n.value))
    }

    /// The result for `key`: the one stored, else `compute()`'s, stored.
    pub fn get_or_try_insert<E>(
        &self,
        key: K,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<&V, E> {
        if let Some(v) = self.get(&key) {
            return Ok(v);
        }
        let value = compute()?;
        self.computed.fetch_add(1, Ordering::Relaxed);
        let mut node = Box::new(Node {
            key,
            value,
            next: OnceLock::new(),
        });
        let mut slot = &self.head;
        loop {
            if let Some(n) = slot.get() {
                if n.key == node.key {
                    return Ok(&n.value);
                }
                slot = &n.next;
                continue;
            }
            match slot.set(node) {
                Ok(()) => break,
                // Another thread appended first: walk on from its node.
                Err(back) => node = back,
            }
        }
        let stored = slot.get().map(|n| &n.value);
        Ok(stored.expect("the link was just set"))
    }

    /// How many results were computed (a key computed twice at once counts twice).
    pub fn computed(&self) -> usize {
        self.computed.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::Memo;

    #[test]
    fn each_key_is_computed_once_and_kept_in_place() {
        let m: Memo<u32, String> = Memo::new();
        let a = m.get_or_try_insert::<()>(1, || Ok("one".into())).unwrap() as *const String;
        let b = m.get_or_try_insert::<()>(2, || Ok("two".into())).unwrap();
        assert_eq!(b, "two");
        let again = m
            .get_or_try_insert::<()>(1, || panic!("recomputed"))
            .unwrap();
        assert!(std::ptr::eq(a, again));
        assert_eq!(m.computed(), 2);
        assert_eq!(m.first().map(|(k, _)| *k), Some(1));
        assert!(m.get_or_try_insert(3, || Err("failed")).is_err());
        assert_eq!(m.computed(), 2);
        assert!(m.get(&3).is_none());
    }

    #[test]
    fn threads_share_one_result_per_key() {
        let m: Memo<u32, u64> = Memo::new();
        std::thread::scope(|s| {
            for t in 0..4u64 {
                let m = &m;
                s.spawn(move || {
                    for k in 0..50u32 {
                        let v = *m
                            .get_or_try_insert::<()>(k, || Ok(u64::from(k) * 7))
                            .unwrap();
                        assert_eq!(v, u64::from(k) * 7, "thread {t}");
                    }
                });
            }
        });
        for k in 0..50u32 {
            assert_eq!(m.get(&k), Some(&(u64::from(k) * 7)));
        }
        assert!(m.computed() >= 50);
    }
}
