//! Gather loops write only their own particle: a run gives the same bytes
//! for any number of threads.

use crate::common::*;

/// The run is large enough for the parallel path.
const PARTICLES: usize = 8000;
const _: () = assert!(PARTICLES > sphgas::parallel::PARALLEL_THRESHOLD);

#[test]
fn two_dimensional_run_is_bit_identical_for_one_and_two_threads() {
    let one = csv_after(SOD_2D, PARTICLES, 0.03, 1);
    let two = csv_after(SOD_2D, PARTICLES, 0.03, 2);
    assert!(one.len() > 100_000);
    assert!(one == two, "CSV output differs between 1 and 2 threads");
}
