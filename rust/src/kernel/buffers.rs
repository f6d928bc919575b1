//! Reuse of large result columns between sweeps.
//!
//! A 10^6-point long frame is ~250 MB of columns (`f_hz`, `sigma`, the axes, `point`,
//! `mode`). Memory fresh from the OS costs a page fault and a kernel zero-fill on its first
//! touch, although a sweep overwrites every value anyway: on this 2-core VM, 5 % of a
//! 10^6-point sweep's CPU samples (perf: `clear_page_erms`), and reuse makes such a sweep
//! 7-10 % faster (paired A/B runs, `bench_sweep.py --reuse-pairs`), more in a process
//! whose memory the VM has not backed yet. So a column that its frame has released is kept
//! on a [`Shelf`] (up to a byte limit) and handed to the next sweep that asks for a column of
//! the same type and length: repeated maps of one size, and the chunks of a streamed
//! sweep, then write into memory that is already mapped.
//!
//! A column from the shelf holds the values of its previous use: callers must overwrite
//! every element (the sweep fills do; tests poison the shelf with [`Shelf::poison`] to
//! check). Only buffers of at least [`MIN_BYTES`] are kept; a buffer above the limit is
//! freed, and the oldest buffers go first when the limit is reached.

use std::collections::VecDeque;
use std::sync::{Mutex, MutexGuard};

/// Buffers smaller than this are freed as usual. 64 KiB: glibc serves larger blocks by
/// `mmap` and unmaps them on free, so even a 10^4-point sweep's columns came back as fresh
/// pages each call (a summary sweep of 10^4 points took 3.2 ms with a 1 MiB floor, 2.3 ms
/// with this one).
pub const MIN_BYTES: usize = 1 << 16;

/// Default limit on the bytes a [`Shelf`] keeps: two 10^6-point long frames.
pub const DEFAULT_LIMIT: usize = 512 << 20;

/// At most this many buffers of one type and length are kept: one frame's columns of a
/// sweep over up to five axes (a long frame has the axes, `point`, `f_hz` and `sigma` of
/// one length). More would only pile up when several frames of one shape are freed
/// together (a streamed sweep's chunks whose frames Python frees late).
pub const MAX_PER_SHAPE: usize = 8;

/// A column of one of the element types the result frames use.
#[derive(Debug)]
pub enum Buffer {
    F64(Vec<f64>),
    I64(Vec<i64>),
    I16(Vec<i16>),
    I8(Vec<i8>),
    U8(Vec<u8>),
    Bool(Vec<bool>),
}

impl Buffer {
    /// Bytes of the values (after [`Buffer::trim`], what the allocation holds).
    pub fn bytes(&self) -> usize {
        match self {
            Buffer::F64(v) => v.len() * 8,
            Buffer::I64(v) => v.len() * 8,
            Buffer::I16(v) => v.len() * 2,
            Buffer::I8(v) => v.len(),
            Buffer::U8(v) => v.len(),
            Buffer::Bool(v) => v.len(),
        }
    }

    /// Drop spare capacity, so that [`Buffer::bytes`] is what the buffer holds (the
    /// sweeps' columns are allocated at their exact size and have none).
    fn trim(&mut self) {
        match self {
            Buffer::F64(v) => v.shrink_to_fit(),
            Buffer::I64(v) => v.shrink_to_fit(),
            Buffer::I16(v) => v.shrink_to_fit(),
            Buffer::I8(v) => v.shrink_to_fit(),
            Buffer::U8(v) => v.shrink_to_fit(),
            Buffer::Bool(v) => v.shrink_to_fit(),
        }
    }

    /// Whether `other` holds values of the same type and number.
    fn same_shape(&self, other: &Buffer) -> bool {
        std::mem::discriminant(self) == std::mem::discriminant(other)
            && self.bytes() == other.bytes()
    }

    /// Overwrite every value with a marker no sweep produces by accident.
    fn poison(&mut self) {
        match self {
            Buffer::F64(v) => v.fill(f64::from_bits(0x7ff4_dead_beef_0001)),
            Buffer::I64(v) => v.fill(-0x0dea_dbee),
            Buffer::I16(v) => v.fill(-99),
            Buffer::I8(v) => v.fill(-99),
            Buffer::U8(v) => v.fill(0xa5),
            Buffer::Bool(v) => v.fill(true),
        }
    }
}

/// Element types a [`Buffer`] can hold.
pub trait Reusable: Copy + Sized {
    /// `v` as a [`Buffer`].
    fn into_buffer(v: Vec<Self>) -> Buffer;
    /// The vector of this type inside `b`, or `b` back.
    fn from_buffer(b: Buffer) -> Result<Vec<Self>, Buffer>;
    /// Whether `b` holds `len` values of this type.
    fn holds(b: &Buffer, len: usize) -> bool;
}

macro_rules! reusable {
    ($t:ty, $variant:ident) => {
        impl Reusable for $t {
            fn into_buffer(v: Vec<Self>) -> Buffer {
                Buffer::$variant(v)
            }
            fn from_buffer(b: Buffer) -> Result<Vec<Self>, Buffer> {
                match b {
                    Buffer::$variant(v) => Ok(v),
                    other => Err(other),
                }
            }
            fn holds(b: &Buffer, len: usize) -> bool {
                matches!(b, Buffer::$variant(v) if v.len() == len)
            }
        }
    };
}
reusable!(f64, F64);
reusable!(i64, I64);
reusable!(i16, I16);
reusable!(i8, I8);
reusable!(u8, U8);
reusable!(bool, Bool);

/// Released columns, oldest first, holding at most `limit` bytes.
#[derive(Debug)]
pub struct Shelf {
    limit: usize,
    held: VecDeque<Buffer>,
    bytes: usize,
}

impl Shelf {
    /// An empty shelf that keeps at most `limit` bytes.
    pub const fn new(limit: usize) -> Self {
        Shelf {
            limit,
            held: VecDeque::new(),
            bytes: 0,
        }
    }

    /// Bytes held now.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// The byte limit.
    pub fn limit(&self) -> usize {
        self.limit
    }

    /// Change the byte limit, freeing the oldest buffers that no longer fit.
    pub fn set_limit(&mut self, limit: usize) {
        self.limit = limit;
        self.shrink_to(limit);
    }

    /// The most recently released column of type `T` and exactly `len` values, if any
    /// (its values are those of its previous use).
    pub fn take<T: Reusable>(&mut self, len: usize) -> Option<Vec<T>> {
        let at = self.held.iter().rposition(|b| T::holds(b, len))?;
        let v = T::from_buffer(self.held.remove(at)?).ok()?;
        self.bytes -= v.len() * std::mem::size_of::<T>();
        Some(v)
    }

    /// Keep `v` for a later [`Shelf::take`] (freed instead when smaller than
    /// [`MIN_BYTES`] or larger than the limit; older buffers are freed to make room).
    pub fn give<T: Reusable>(&mut self, v: Vec<T>) {
        self.give_buffer(T::into_buffer(v));
    }

    /// [`Shelf::give`] for a [`Buffer`].
    pub fn give_buffer(&mut self, mut b: Buffer) {
        b.trim();
        let bytes = b.bytes();
        if bytes < MIN_BYTES || bytes > self.limit {
            return;
        }
        if self.held.iter().filter(|h| h.same_shape(&b)).count() >= MAX_PER_SHAPE {
            return;
        }
        self.shrink_to(self.limit - bytes);
        self.bytes += bytes;
        self.held.push_back(b);
    }

    /// Free everything; returns the bytes released.
    pub fn clear(&mut self) -> usize {
        let bytes = self.bytes;
        self.held.clear();
        self.bytes = 0;
        bytes
    }

    /// Overwrite every held value with a marker (tests: a sweep that leaves any element
    /// of a reused column unwritten shows the marker in its frame).
    pub fn poison(&mut self) {
        for b in self.held.iter_mut() {
            b.poison();
        }
    }

    fn shrink_to(&mut self, keep: usize) {
        while self.bytes > keep {
            match self.held.pop_front() {
                Some(b) => self.bytes -= b.bytes(),
                None => break,
            }
        }
    }
}

/// The process's shelf (a poisoned lock is taken over: the shelf holds only plain data).
pub fn shelf() -> MutexGuard<'static, Shelf> {
    static SHELF: Mutex<Shelf> = Mutex::new(Shelf::new(DEFAULT_LIMIT));
    SHELF.lock().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MB: usize = 1 << 20;

    #[test]
    fn takes_back_the_same_type_and_length_only() {
        let mut s = Shelf::new(64 * MB);
        let f = vec![1.5f64; MB / 4]; // 2 MiB
        let ptr = f.as_ptr();
        s.give(f);
        assert_eq!(s.bytes(), 2 * MB);
        // Same bytes, other type or length: no.
        assert!(s.take::<i64>(MB / 4).is_none());
        assert!(s.take::<f64>(MB / 4 + 1).is_none());
        assert!(s.take::<u8>(2 * MB).is_none());
        let back = s.take::<f64>(MB / 4).expect("held");
        assert_eq!(back.as_ptr(), ptr, "the same allocation comes back");
        assert_eq!(back[17], 1.5, "with its old values");
        assert_eq!(s.bytes(), 0);
        assert!(s.take::<f64>(MB / 4).is_none());
    }

    #[test]
    fn finds_a_type_behind_others_of_the_same_size() {
        let mut s = Shelf::new(64 * MB);
        s.give(vec![0u8; 2 * MB]);
        s.give(vec![true; 2 * MB]);
        s.give(vec![0i8; 2 * MB]);
        assert_eq!(s.take::<u8>(2 * MB).map(|v| v.len()), Some(2 * MB));
        assert_eq!(s.take::<bool>(2 * MB).map(|v| v[0]), Some(true));
        assert_eq!(s.bytes(), 2 * MB);
    }

    #[test]
    fn limit_frees_oldest_first_and_skips_small_and_huge() {
        let mut s = Shelf::new(5 * MB);
        s.give(vec![0u8; MIN_BYTES - 1]); // below MIN_BYTES: freed
        assert_eq!(s.bytes(), 0);
        s.give(vec![0u8; 6 * MB]); // above the limit: freed
        assert_eq!(s.bytes(), 0);
        s.give(vec![1u8; 2 * MB]);
        s.give(vec![2u8; 2 * MB]);
        s.give(vec![3u8; 2 * MB]); // 6 MiB > 5: the oldest (1) goes
        assert_eq!(s.bytes(), 4 * MB);
        assert_eq!(s.take::<u8>(2 * MB).map(|v| v[0]), Some(3), "newest first");
        assert_eq!(s.take::<u8>(2 * MB).map(|v| v[0]), Some(2));
        assert!(s.take::<u8>(2 * MB).is_none());
        s.give(vec![4u8; 2 * MB]);
        s.give(vec![5u8; 3 * MB]);
        s.set_limit(3 * MB);
        assert_eq!(s.bytes(), 3 * MB);
        assert_eq!(s.take::<u8>(3 * MB).map(|v| v[0]), Some(5));
        s.set_limit(0);
        s.give(vec![6u8; 2 * MB]);
        assert_eq!(s.bytes(), 0, "limit 0 keeps nothing");
    }

    #[test]
    fn keeps_at_most_max_per_shape_of_one_shape() {
        let mut s = Shelf::new(256 * MB);
        for k in 0..MAX_PER_SHAPE + 3 {
            s.give(vec![k as u8; 2 * MB]);
        }
        s.give(vec![0i8; 2 * MB]); // same bytes, other type: kept
        assert_eq!(s.bytes(), (MAX_PER_SHAPE + 1) * 2 * MB);
        let newest: Vec<u8> = s.take(2 * MB).expect("held");
        assert_eq!(
            newest[0] as usize,
            MAX_PER_SHAPE - 1,
            "the surplus was freed"
        );
    }

    #[test]
    fn trims_spare_capacity_and_clears() {
        let mut s = Shelf::new(64 * MB);
        let mut v = Vec::with_capacity(4 * MB);
        v.resize(2 * MB, 7u8);
        s.give(v);
        let back: Vec<u8> = s.take(2 * MB).expect("held");
        assert_eq!(back.capacity(), 2 * MB);
        s.give(back);
        s.give(vec![0.0f64; MB]);
        assert_eq!(s.clear(), 10 * MB);
        assert_eq!(s.bytes(), 0);
    }

    #[test]
    fn poison_marks_every_value() {
        let mut s = Shelf::new(64 * MB);
        s.give(vec![0.0f64; MB]);
        s.give(vec![false; 2 * MB]);
        s.give(vec![0i64; MB]);
        s.poison();
        let f: Vec<f64> = s.take(MB).expect("held");
        assert!(f.iter().all(|x| x.is_nan()));
        let b: Vec<bool> = s.take(2 * MB).expect("held");
        assert!(b.iter().all(|&x| x));
        let i: Vec<i64> = s.take(MB).expect("held");
        assert!(i.iter().all(|&x| x < 0));
    }
}
