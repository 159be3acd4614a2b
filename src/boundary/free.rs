//! The free gas–vacuum edge (seed section 2.4): nothing acts on the gas; it
//! expands into the vacuum. Particles that fly far away would only stretch
//! the cell list, so gas farther beyond a free side than one box length is
//! removed (and counted) by the sweep after each step ([`super::flow`]).

/// Whether gas `beyond` outside a free side of an axis of length `length`
/// has escaped for good and is removed.
#[inline]
pub fn escaped(beyond: f64, length: f64) -> bool {
    beyond > length
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gas_is_removed_only_beyond_one_box_length() {
        assert!(!escaped(0.5, 1.0));
        assert!(!escaped(1.0, 1.0));
        assert!(escaped(1.0 + 1e-12, 1.0));
    }
}
