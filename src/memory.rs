//! Fallible growth of the large buffers: the particle columns and every
//! buffer the engine keeps per row (the saved state of a step, the rates,
//! the cell and pair lists, the scheme's scratch). Growing them never
//! aborts the process: a [`Reservation`] grows a set of buffers together
//! with `try_reserve` before anything is written, and if one cannot grow
//! it puts the others back to their old capacity and returns
//! [`Error::OutOfMemory`] naming what needed how much. The small buffers
//! (a few per call, not proportional to the particles) are left to the
//! global allocator.

use crate::{Error, Result};
use std::collections::TryReserveError;

/// Grow `v` so that it holds `total` elements without reallocating:
/// amortised (room to double) first, exactly if that much is not there.
pub fn grow<T>(v: &mut Vec<T>, total: usize) -> std::result::Result<(), TryReserveError> {
    if total <= v.capacity() {
        return Ok(());
    }
    let additional = total - v.len();
    v.try_reserve(additional)
        .or_else(|_| v.try_reserve_exact(additional))
}

/// A buffer a [`Reservation`] can grow and put back.
pub trait Buffer {
    fn capacity(&self) -> usize;
    /// Bytes per element.
    fn element_size(&self) -> usize;
    /// [`grow`] to room for `total` elements.
    fn grow_to(&mut self, total: usize) -> std::result::Result<(), TryReserveError>;
    /// Shrink back to `capacity` (not below the length).
    fn shrink_back(&mut self, capacity: usize);
}

impl<T> Buffer for Vec<T> {
    fn capacity(&self) -> usize {
        Vec::capacity(self)
    }
    fn element_size(&self) -> usize {
        std::mem::size_of::<T>()
    }
    fn grow_to(&mut self, total: usize) -> std::result::Result<(), TryReserveError> {
        grow(self, total)
    }
    fn shrink_back(&mut self, capacity: usize) {
        if Vec::capacity(self) > capacity {
            self.shrink_to(capacity);
        }
    }
}

/// Buffers to grow together to room for a number of elements each (see the
/// module doc); also counts the bytes of buffers that do not exist yet.
#[derive(Default)]
pub struct Reservation<'a> {
    buffers: Vec<(&'a mut dyn Buffer, usize)>,
    /// Bytes counted without a buffer to grow (columns added later).
    uncounted: u64,
}

impl<'a> Reservation<'a> {
    pub fn new() -> Self {
        Reservation::default()
    }

    /// Grow `buffer` to room for `total` elements.
    pub fn add(&mut self, buffer: &'a mut dyn Buffer, total: usize) {
        self.buffers.push((buffer, total));
    }

    /// Count `bytes` in [`Reservation::bytes`] for a buffer made later.
    pub fn count(&mut self, bytes: u64) {
        self.uncounted += bytes;
    }

    /// What all the buffers take at the sizes asked for.
    pub fn bytes(&self) -> u64 {
        self.buffers
            .iter()
            .map(|(b, total)| (*total as u64).saturating_mul(b.element_size() as u64))
            .fold(self.uncounted, u64::saturating_add)
    }

    /// Grow every buffer, or none: on failure each is put back to its old
    /// capacity and the error says that `what`, for `particles` rows,
    /// needs [`Reservation::bytes`].
    pub fn commit(mut self, what: &str, particles: usize) -> Result<()> {
        let bytes = self.bytes();
        let mut old = Vec::with_capacity(self.buffers.len());
        for k in 0..self.buffers.len() {
            let (buffer, total) = &mut self.buffers[k];
            old.push(buffer.capacity());
            if buffer.grow_to(*total).is_err() {
                for (b, &cap) in self.buffers[..k].iter_mut().zip(&old) {
                    b.0.shrink_back(cap);
                }
                return Err(Error::out_of_memory(what, bytes, particles as u64));
            }
        }
        Ok(())
    }
}

/// `bytes` for people: "310 MB", "3.2 GB" (powers of 1000; two significant
/// digits at least).
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} B")
    } else if value < 10.0 {
        format!("{value:.1} {}", UNITS[unit])
    } else {
        format!("{value:.0} {}", UNITS[unit])
    }
}

/// `n` with its digits in groups of three: "2 100 000".
pub fn format_count(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_counts_read_as_people_write_them() {
        assert_eq!(format_bytes(512), "512 B");
        assert_eq!(format_bytes(3_221_225_472), "3.2 GB");
        assert_eq!(format_bytes(310_400_000), "310 MB");
        assert_eq!(format_count(2_100_000), "2 100 000");
        assert_eq!(format_count(999), "999");
        assert_eq!(format_count(1000), "1 000");
    }

    #[test]
    fn a_reservation_that_cannot_be_had_changes_no_capacity() {
        let mut small: Vec<u64> = Vec::with_capacity(4);
        small.push(1);
        let mut huge: Vec<u64> = Vec::new();
        let before = small.capacity();
        let mut r = Reservation::new();
        r.add(&mut small, 1 << 20);
        // Far more than any address space: refused by the allocator.
        r.add(&mut huge, usize::MAX / 16);
        let e = r.commit("the test columns", 1 << 20).unwrap_err();
        assert!(matches!(e, Error::OutOfMemory { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("out of memory: the test columns need "),
            "{e}"
        );
        assert_eq!(small.capacity(), before);
        assert_eq!(small, [1]);
        assert_eq!(huge.capacity(), 0);
    }

    #[test]
    fn a_reservation_grows_every_buffer() {
        let mut a: Vec<u32> = Vec::new();
        let mut b: Vec<[f64; 3]> = vec![[0.0; 3]; 2];
        let mut r = Reservation::new();
        r.add(&mut a, 100);
        r.add(&mut b, 100);
        r.count(8);
        assert_eq!(r.bytes(), 100 * 4 + 100 * 24 + 8);
        r.commit("x", 100).unwrap();
        assert!(a.capacity() >= 100 && b.capacity() >= 100);
    }
}
