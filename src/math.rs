//! Vectors of the simulation space.
use nalgebra::SVector;

/// A point or vector in D-dimensional space.
pub type Vector<const D: usize> = SVector<f64, D>;

/// The point with coordinates `c` (missing ones 0), or the origin for None:
/// an optional `centre` of a scene.
pub fn point_or_origin<const D: usize>(c: Option<&[f64]>) -> Vector<D> {
    Vector::<D>::from_fn(|a, _| c.and_then(|c| c.get(a)).copied().unwrap_or(0.0))
}

/// (b − a)/|a|, or b − a when a = 0: how much a conserved quantity drifted.
pub fn relative_change(a: f64, b: f64) -> f64 {
    if a != 0.0 {
        (b - a) / a.abs()
    } else {
        b - a
    }
}

/// Names of the axes, for messages and scene keys.
pub const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// A running integral F(x) = ∫₀ˣ f(s) ds of a non-negative f, tabulated once
/// on a uniform grid over [0, x_max] by Simpson's rule on each interval and
/// interpolated between the nodes by the cubic Hermite with the exact slope
/// f at both ends. Beyond x_max it is constant (f taken as 0 there).
/// Used for enclosed masses: the halo's M(<r), the disk's M(<R).
#[derive(Clone, Debug, PartialEq)]
pub struct RunningIntegral {
    step: f64,
    value: Vec<f64>,
    slope: Vec<f64>,
}

impl RunningIntegral {
    /// Tabulate ∫₀ˣ f on `nodes` (≥ 2) nodes up to `x_max` (> 0).
    pub fn new(f: impl Fn(f64) -> f64, x_max: f64, nodes: usize) -> Self {
        assert!(
            nodes >= 2 && x_max > 0.0,
            "a table needs 2 nodes and x_max > 0"
        );
        let step = x_max / (nodes - 1) as f64;
        let mut value = Vec::with_capacity(nodes);
        let slope: Vec<f64> = (0..nodes).map(|k| f(k as f64 * step)).collect();
        let mut sum = 0.0;
        value.push(0.0);
        for k in 1..nodes {
            let (a, b) = ((k - 1) as f64 * step, k as f64 * step);
            sum += step / 6.0 * (slope[k - 1] + 4.0 * f(0.5 * (a + b)) + slope[k]);
            value.push(sum);
        }
        RunningIntegral { step, value, slope }
    }

    /// The end of the table.
    pub fn x_max(&self) -> f64 {
        self.step * (self.value.len() - 1) as f64
    }

    /// F(x_max), the whole integral.
    pub fn total(&self) -> f64 {
        *self.value.last().expect("at least two nodes")
    }

    /// F(x) (0 for x ≤ 0, the total beyond the table).
    pub fn at(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let u = x / self.step;
        let k = u.floor() as usize;
        if k + 1 >= self.value.len() {
            return self.total();
        }
        self.hermite(k, u - k as f64)
    }

    /// The x in [0, x_max] with F(x) = y, for 0 ≤ y ≤ the total (clamped
    /// outside): the interval by bisection of the table, then the Hermite
    /// cubic inverted by bisection to round-off.
    pub fn inverse(&self, y: f64) -> f64 {
        if y <= 0.0 {
            return 0.0;
        }
        if y >= self.total() {
            return self.x_max();
        }
        // The last node with value <= y.
        let k = self.value.partition_point(|&v| v <= y) - 1;
        let (mut a, mut b) = (0.0f64, 1.0f64);
        for _ in 0..60 {
            let t = 0.5 * (a + b);
            if self.hermite(k, t) <= y {
                a = t;
            } else {
                b = t;
            }
        }
        (k as f64 + 0.5 * (a + b)) * self.step
    }

    /// The cubic Hermite on interval k at t ∈ [0, 1].
    fn hermite(&self, k: usize, t: f64) -> f64 {
        let h = self.step;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * self.value[k]
            + (t3 - 2.0 * t2 + t) * h * self.slope[k]
            + (-2.0 * t3 + 3.0 * t2) * self.value[k + 1]
            + (t3 - t2) * h * self.slope[k + 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_integral_and_its_inverse() {
        // ∫₀ˣ 2s ds = x²: Simpson and the Hermite are exact for it.
        let t = RunningIntegral::new(|s| 2.0 * s, 3.0, 7);
        for &x in &[0.0, 0.1, 0.5, 1.7, 2.99, 3.0] {
            assert!((t.at(x) - x * x).abs() < 1e-14, "{x}");
            assert!((t.inverse(x * x) - x).abs() < 1e-12, "{x}");
        }
        assert_eq!(t.at(5.0), 9.0);
        assert_eq!(t.inverse(10.0), 3.0);
        // A non-polynomial integrand: ∫₀ˣ cos = sin x.
        let c = RunningIntegral::new(f64::cos, 1.5, 400);
        assert!((c.at(1.234) - 1.234f64.sin()).abs() < 1e-12);
        assert!((c.inverse(0.5) - 0.5f64.asin()).abs() < 1e-12);
    }
}
