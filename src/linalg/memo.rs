//! A memo of a pure function of matrices, keyed by the exact bits of its inputs.
//!
//! A design solves the same matrix more than once where two analyses meet at one speed (the
//! sampled plant of the whole rotor at a grid speed, the closed loop of PID alone there), each
//! building it anew from the same inputs. A result kept under the bits of every input (and
//! the dimensions) is the same function of the same bits, so returning it is the same numbers
//! as computing it again. The key holds the inputs themselves, not a digest of them: a hit is
//! an exact match.
//!
//! The memo keeps results up to a budget of 8-byte words (key and value together) and starts
//! anew when the next one would exceed it, so a long-running process (a Monte Carlo sweep of
//! many designs) holds at most that much.

use faer::MatRef;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::{Arc, Mutex, OnceLock};

/// A multiply-rotate hash of 8-byte words (the keys are long runs of floating-point bits, all
/// of which are compared on a hit; the hash only spreads them over the buckets).
#[derive(Default)]
pub struct WordHasher(u64);

impl Hasher for WordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            let w = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
            self.write_u64(w);
        }
        for &b in chunks.remainder() {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, w: usize) {
        self.write_u64(w as u64);
    }
}

type Kept<V> = Mutex<(
    HashMap<Vec<u64>, Arc<V>, BuildHasherDefault<WordHasher>>,
    usize,
)>;

/// The kept results of one function (module doc), up to `budget` words.
pub struct BitsMemo<V> {
    kept: OnceLock<Kept<V>>,
    budget: usize,
}

impl<V> BitsMemo<V> {
    /// An empty memo that keeps up to `budget` 8-byte words.
    pub const fn new(budget: usize) -> Self {
        Self {
            kept: OnceLock::new(),
            budget,
        }
    }

    /// The result kept under `key`, if any.
    pub fn get(&self, key: &[u64]) -> Option<Arc<V>> {
        let kept = self.kept.get_or_init(Default::default);
        kept.lock().ok().and_then(|m| m.0.get(key).cloned())
    }

    /// The result kept under `key`, else `compute()` kept under it (`words`: the result's size
    /// in 8-byte words). Errors are not kept.
    pub fn get_or_try<E>(
        &self,
        key: Vec<u64>,
        words: usize,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<Arc<V>, E> {
        if let Some(v) = self.get(&key) {
            return Ok(v);
        }
        let kept = self.kept.get_or_init(Default::default);
        let value = Arc::new(compute()?);
        let weight = key.len() + words;
        if weight <= self.budget {
            if let Ok(mut m) = kept.lock() {
                if m.1 + weight > self.budget {
                    m.0.clear();
                    m.1 = 0;
                }
                m.1 += weight;
                m.0.insert(key, Arc::clone(&value));
            }
        }
        Ok(value)
    }
}

/// The key of matrices `mats` and scalars `extra`: each matrix's dimensions and the bits of
/// its entries (column by column), then the scalars' bits.
pub fn key_of(mats: &[MatRef<'_, f64>], extra: &[f64]) -> Vec<u64> {
    let words: usize = mats.iter().map(|m| 2 + m.nrows() * m.ncols()).sum();
    let mut key = Vec::with_capacity(words + extra.len());
    for m in mats {
        key.push(m.nrows() as u64);
        key.push(m.ncols() as u64);
        for c in m.col_iter() {
            key.extend(c.iter().map(|v| v.to_bits()));
        }
    }
    key.extend(extra.iter().map(|v| v.to_bits()));
    key
}

#[cfg(test)]
mod tests {
    use super::{key_of, BitsMemo};
    use faer::Mat;

    /// A second call with the same bits returns the kept result without computing; a matrix
    /// differing in one bit of one entry (or only in its shape) is another key; an error is
    /// not kept; a memo over its budget starts anew.
    #[test]
    fn same_bits_hit_and_any_other_bit_misses() {
        let memo: BitsMemo<f64> = BitsMemo::new(30);
        let a = Mat::from_fn(3, 3, |i, j| (i + 2 * j) as f64 + 0.1);
        let mut b = a.clone();
        b[(2, 1)] = f64::from_bits(b[(2, 1)].to_bits() + 1);
        let calls = std::cell::Cell::new(0);
        let f = |x: f64| {
            calls.set(calls.get() + 1);
            Ok::<f64, ()>(x)
        };
        let k = |m: &Mat<f64>| key_of(&[m.as_ref()], &[0.5]);
        assert_eq!(*memo.get_or_try(k(&a), 1, || f(1.0)).unwrap(), 1.0);
        assert_eq!(*memo.get_or_try(k(&a), 1, || f(9.0)).unwrap(), 1.0);
        assert_eq!(calls.get(), 1);
        assert_eq!(*memo.get_or_try(k(&b), 1, || f(2.0)).unwrap(), 2.0);
        assert_eq!(calls.get(), 2);
        let flat = Mat::from_fn(1, 9, |_, j| a[(j % 3, j / 3)]);
        assert_ne!(key_of(&[flat.as_ref()], &[0.5]), k(&a));
        assert!(memo.get_or_try(k(&flat), 1, || Err::<f64, ()>(())).is_err());
        assert_eq!(*memo.get_or_try(k(&flat), 1, || f(3.0)).unwrap(), 3.0);
        // a third result of 12 + 1 words exceeds 30: it started the memo anew
        assert_eq!(*memo.get_or_try(k(&a), 1, || f(4.0)).unwrap(), 4.0);
    }
}
