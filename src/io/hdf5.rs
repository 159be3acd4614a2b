//! Snapshots as HDF5 in the SWIFT/GADGET layout, read by h5py, swiftsimio
//! and yt's `gadget_hdf5` frontend; and gas particles read back from such a
//! file as initial conditions ([`read_hdf5_particles`]).
//!
//! Written by the pure-Rust `hdf5-pure` crate (pinned exactly in
//! Cargo.toml): no system HDF5 library to install, and no C symbols in
//! `libsphgas` that could clash with a host code's own HDF5.
//!
//! Layout:
//! - `Header` attributes: `NumPart_ThisFile` (6 × i64, gas in slot 0),
//!   `NumPart_Total` and `NumPart_Total_HighWord` (6 × u32, the low and high
//!   32 bits), `MassTable` (6 zeros: masses are per particle), `Time`,
//!   `Redshift` (0), `Scale-factor` (1), `NumFilesPerSnapshot` (1) and
//!   `Dimension` as one-element arrays, `Flag_Entropy_ICs` (0), `BoxSize`
//!   (3: the box's length on each axis, 1 on unused axes), and our own
//!   `BoxLowerCorner` (3): the coordinates are the simulation's own, so the
//!   box is `[BoxLowerCorner, BoxLowerCorner + BoxSize]` (pass it as yt's
//!   `bounding_box` when it is not at the origin);
//! - `Units`: the five `Unit … in cgs (U_…)` attributes, all 1 (the library
//!   has no units of its own: a scene's numbers are taken as cgs);
//! - `Cosmology` (`Cosmological run` 0), `HydroScheme` (`Adiabatic index`
//!   γ, `Scheme`: the scheme's TOML), `Code` (`Code` "sphgas", its version,
//!   `Git Revision`), `Parameters` (`Scene`);
//! - `PartType0/`: `Coordinates` and `Velocities` (N × 3, zeros in unused
//!   axes), `Masses`, `Density`, `InternalEnergy` (specific), `Pressure`,
//!   `SoundSpeeds`, `SmoothingLength` (N, f64), `ParticleIDs` (N, u64), then
//!   the scheme's output columns by name; each with SWIFT's per-dataset unit
//!   attributes (`U_M exponent` … `U_T exponent`, `a-scale exponent`,
//!   `h-scale exponent`, the conversion factors, `Description`).

use super::{ParticleTable, Provenance, SnapshotInfo};
use crate::diagnostics::Snapshot;
use crate::eos::IdealGas;
use crate::math::AXIS_NAMES;
use crate::{Error, Result};
use hdf5_pure::{AttrValue, File, FileBuilder, GroupBuilder};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

/// A quantity's unit as powers of mass, length, time (current and
/// temperature are always 0 here).
#[derive(Clone, Copy)]
struct Unit {
    mass: f32,
    length: f32,
    time: f32,
}

const fn unit(mass: f32, length: f32, time: f32) -> Unit {
    Unit { mass, length, time }
}

const NONE: Unit = unit(0.0, 0.0, 0.0);

/// The standard datasets: name, unit, description.
const LENGTH: Unit = unit(0.0, 1.0, 0.0);
const VELOCITY: Unit = unit(0.0, 1.0, -1.0);
const MASS: Unit = unit(1.0, 0.0, 0.0);
const DENSITY: Unit = unit(1.0, -3.0, 0.0);
const SPECIFIC_ENERGY: Unit = unit(0.0, 2.0, -2.0);
const PRESSURE: Unit = unit(1.0, -1.0, -2.0);

/// The attributes SWIFT gives every dataset, so that swiftsimio attaches
/// units to it.
fn unit_attributes(d: &mut hdf5_pure::DatasetBuilder, u: Unit, description: &str) {
    let f = |x: f32| AttrValue::F32Array(vec![x]);
    let expression = [("g", u.mass), ("cm", u.length), ("s", u.time)]
        .iter()
        .filter(|(_, p)| *p != 0.0)
        .map(|(s, p)| format!("{s}^{p}"))
        .collect::<Vec<_>>()
        .join(" ");
    d.set_attr("U_M exponent", f(u.mass))
        .set_attr("U_L exponent", f(u.length))
        .set_attr("U_t exponent", f(u.time))
        .set_attr("U_I exponent", f(0.0))
        .set_attr("U_T exponent", f(0.0))
        .set_attr("a-scale exponent", f(0.0))
        .set_attr("h-scale exponent", f(0.0))
        .set_attr(
            "Conversion factor to CGS (not including cosmological corrections)",
            AttrValue::F64Array(vec![1.0]),
        )
        .set_attr(
            "Conversion factor to physical CGS (including cosmological corrections)",
            AttrValue::F64Array(vec![1.0]),
        )
        .set_attr(
            "Expression for physical CGS units",
            AttrValue::String(if expression.is_empty() {
                "[ - ] ".into()
            } else {
                expression
            }),
        )
        .set_attr("Value stored as physical", AttrValue::I32Array(vec![1]))
        .set_attr(
            "Property can be converted to comoving",
            AttrValue::I32Array(vec![0]),
        )
        .set_attr("Description", AttrValue::String(description.into()));
}

/// `values` (`d` per particle) as N × 3, zeros in the unused axes.
fn three_vectors(values: &[f64], d: usize) -> Vec<f64> {
    let mut out = vec![0.0; values.len() / d.max(1) * 3];
    for (k, v) in values.chunks_exact(d).enumerate() {
        out[3 * k..3 * k + d].copy_from_slice(v);
    }
    out
}

fn group_attrs(g: &mut GroupBuilder, attrs: Vec<(&str, AttrValue)>) {
    for (name, value) in attrs {
        g.set_attr(name, value);
    }
}

/// Write `s` as HDF5 (see the module doc).
pub fn write_hdf5<W: Write>(out: W, s: &Snapshot, header: &SnapshotInfo) -> std::io::Result<()> {
    let n = s.len();
    let d = s.dimension;
    let mut lo = [0.0; 3];
    let mut size = [1.0; 3];
    for a in 0..d.min(header.lo.len()).min(header.hi.len()) {
        lo[a] = header.lo[a];
        size[a] = header.hi[a] - header.lo[a];
    }
    let mut b = FileBuilder::new();

    let mut h = b.create_group("Header");
    let mut this_file = vec![0i64; 6];
    this_file[0] = n as i64;
    let (mut low, mut high) = (vec![0u32; 6], vec![0u32; 6]);
    low[0] = (n as u64 & 0xffff_ffff) as u32;
    high[0] = (n as u64 >> 32) as u32;
    group_attrs(
        &mut h,
        vec![
            ("NumPart_ThisFile", AttrValue::I64Array(this_file)),
            ("NumPart_Total", AttrValue::U32Array(low)),
            ("NumPart_Total_HighWord", AttrValue::U32Array(high)),
            ("MassTable", AttrValue::F64Array(vec![0.0; 6])),
            ("Time", AttrValue::F64Array(vec![s.time])),
            ("Redshift", AttrValue::F64Array(vec![0.0])),
            ("Scale-factor", AttrValue::F64Array(vec![1.0])),
            ("NumFilesPerSnapshot", AttrValue::I32Array(vec![1])),
            ("Dimension", AttrValue::I32Array(vec![d as i32])),
            ("Flag_Entropy_ICs", AttrValue::I32Array(vec![0; 6])),
            ("BoxSize", AttrValue::F64Array(size.to_vec())),
            ("BoxLowerCorner", AttrValue::F64Array(lo.to_vec())),
        ],
    );
    b.add_group(h.finish());

    let mut units = b.create_group("Units");
    for name in [
        "Unit mass in cgs (U_M)",
        "Unit length in cgs (U_L)",
        "Unit time in cgs (U_t)",
        "Unit current in cgs (U_I)",
        "Unit temperature in cgs (U_T)",
    ] {
        units.set_attr(name, AttrValue::F64Array(vec![1.0]));
    }
    b.add_group(units.finish());

    let p = &header.provenance;
    let mut cosmology = b.create_group("Cosmology");
    cosmology.set_attr("Cosmological run", AttrValue::I32Array(vec![0]));
    b.add_group(cosmology.finish());
    let mut hydro = b.create_group("HydroScheme");
    group_attrs(
        &mut hydro,
        vec![
            ("Adiabatic index", AttrValue::F64Array(vec![header.gamma])),
            ("Scheme", AttrValue::String(nonempty(&p.scheme))),
        ],
    );
    b.add_group(hydro.finish());
    let mut code = b.create_group("Code");
    group_attrs(
        &mut code,
        vec![
            ("Code", AttrValue::String("sphgas".into())),
            (
                "Code Version",
                AttrValue::String(env!("CARGO_PKG_VERSION").into()),
            ),
            ("Git Revision", AttrValue::String(nonempty(&p.revision))),
        ],
    );
    b.add_group(code.finish());
    let mut parameters = b.create_group("Parameters");
    parameters.set_attr("Scene", AttrValue::String(nonempty(&p.scene)));
    b.add_group(parameters.finish());

    let mut gas = b.create_group("PartType0");
    let rows = n as u64;
    let vectors: [(&str, &[f64], Unit, &str); 2] = [
        (
            "Coordinates",
            &s.position,
            LENGTH,
            "Co-moving positions of the particles",
        ),
        (
            "Velocities",
            &s.velocity,
            VELOCITY,
            "Peculiar velocities of the particles",
        ),
    ];
    for (name, values, u, what) in vectors {
        let ds = gas.create_dataset(name);
        ds.with_f64_data(&three_vectors(values, d))
            .with_shape(&[rows, 3]);
        unit_attributes(ds, u, what);
    }
    let scalars: [(&str, &[f64], Unit, &str); 6] = [
        ("Masses", &s.mass, MASS, "Masses of the particles"),
        ("Density", &s.density, DENSITY, "Densities of the particles"),
        (
            "InternalEnergy",
            &s.internal_energy,
            SPECIFIC_ENERGY,
            "Specific internal energies of the particles",
        ),
        (
            "Pressure",
            &s.pressure,
            PRESSURE,
            "Pressures of the particles",
        ),
        (
            "SoundSpeeds",
            &s.sound_speed,
            VELOCITY,
            "Sound speeds of the particles",
        ),
        (
            "SmoothingLength",
            &s.smoothing_length,
            LENGTH,
            "Smoothing lengths of the particles",
        ),
    ];
    for (name, values, u, what) in scalars {
        let ds = gas.create_dataset(name);
        ds.with_f64_data(values).with_shape(&[rows]);
        unit_attributes(ds, u, what);
    }
    let ids = gas.create_dataset("ParticleIDs");
    ids.with_u64_data(&s.id).with_shape(&[rows]);
    unit_attributes(ids, NONE, "Unique IDs of the particles");
    for (name, values) in &s.extra {
        let ds = gas.create_dataset(name);
        ds.with_f64_data(values).with_shape(&[rows]);
        unit_attributes(ds, NONE, &format!("The scheme's column {name}"));
    }
    b.add_group(gas.finish());

    b.finish_to(out).map_err(|e| match e {
        hdf5_pure::Error::Io(e) => e,
        e => std::io::Error::other(e.to_string()),
    })
}

/// An empty attribute string is refused by some readers: say so instead.
fn nonempty(s: &str) -> String {
    if s.is_empty() {
        "unknown".into()
    } else {
        s.to_string()
    }
}

/// Write a snapshot to an HDF5 file, atomically.
pub fn write_hdf5_file(path: &Path, s: &Snapshot, header: &SnapshotInfo) -> Result<()> {
    super::write_atomic_with(path, |w| write_hdf5(w, s, header))
}

/// An HDF5 snapshot read back: the snapshot (every standard dataset and
/// the scheme's columns), the box and γ as written, and the provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct Hdf5Snapshot {
    pub snapshot: Snapshot,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub gamma: Option<f64>,
    pub provenance: Provenance,
}

/// The reader's view of one file, with errors that name the file and the
/// object.
struct Reader<'a> {
    file: File,
    path: &'a Path,
}

impl Reader<'_> {
    fn bad(&self, reason: impl std::fmt::Display) -> Error {
        Error::arg("file", format!("{}: {reason}", self.path.display()))
    }

    fn attrs(&self, group: &str) -> Result<HashMap<String, AttrValue>> {
        self.file
            .group(group)
            .and_then(|g| g.attrs())
            .map_err(|e| self.bad(format!("group {group}: {e}")))
    }

    /// A dataset's values, checked to have `rows` × `width` elements.
    fn f64s(&self, name: &str, rows: usize, width: usize) -> Result<Option<Vec<f64>>> {
        let path = format!("PartType0/{name}");
        let Ok(ds) = self.file.dataset(&path) else {
            return Ok(None);
        };
        let v = ds
            .read_f64()
            .map_err(|e| self.bad(format!("{path}: {e}")))?;
        if v.len() != rows * width {
            return Err(self.bad(format!(
                "{path}: {} values, NumPart_ThisFile[0] = {rows} needs {}",
                v.len(),
                rows * width
            )));
        }
        Ok(Some(v))
    }

    fn required(&self, name: &str, rows: usize, width: usize) -> Result<Vec<f64>> {
        self.f64s(name, rows, width)?
            .ok_or_else(|| self.bad(format!("missing dataset PartType0/{name}")))
    }
}

fn number(v: Option<&AttrValue>) -> Option<f64> {
    match v? {
        AttrValue::F64(x) => Some(*x),
        AttrValue::F32(x) => Some(*x as f64),
        AttrValue::I32(x) => Some(*x as f64),
        AttrValue::I64(x) => Some(*x as f64),
        AttrValue::U32(x) => Some(*x as f64),
        AttrValue::U64(x) => Some(*x as f64),
        AttrValue::F64Array(x) => x.first().copied(),
        AttrValue::F32Array(x) => x.first().map(|&x| x as f64),
        AttrValue::I32Array(x) => x.first().map(|&x| x as f64),
        AttrValue::I64Array(x) => x.first().map(|&x| x as f64),
        AttrValue::U32Array(x) => x.first().map(|&x| x as f64),
        AttrValue::U64Array(x) => x.first().map(|&x| x as f64),
        _ => None,
    }
}

fn numbers(v: Option<&AttrValue>) -> Option<Vec<f64>> {
    match v? {
        AttrValue::F64Array(x) => Some(x.clone()),
        AttrValue::F32Array(x) => Some(x.iter().map(|&x| x as f64).collect()),
        AttrValue::I32Array(x) => Some(x.iter().map(|&x| x as f64).collect()),
        AttrValue::I64Array(x) => Some(x.iter().map(|&x| x as f64).collect()),
        AttrValue::U32Array(x) => Some(x.iter().map(|&x| x as f64).collect()),
        AttrValue::U64Array(x) => Some(x.iter().map(|&x| x as f64).collect()),
        other => number(Some(other)).map(|x| vec![x]),
    }
}

fn text(v: Option<&AttrValue>) -> String {
    match v {
        Some(AttrValue::String(s)) | Some(AttrValue::AsciiString(s)) => s.clone(),
        _ => String::new(),
    }
}

/// The first `d` of every 3 values.
fn first_axes(values: &[f64], d: usize) -> Vec<f64> {
    values
        .chunks_exact(3)
        .flat_map(|v| v[..d].iter().copied())
        .collect()
}

/// Read an HDF5 snapshot in the layout of [`write_hdf5`] (or a SWIFT or
/// GADGET file with the same names: gas in `PartType0`, `Dimension` in the
/// header, 3 when absent). Errors are [`Error::InvalidArgument`] under
/// `file`, starting with the path.
pub fn read_hdf5(path: &Path) -> Result<Hdf5Snapshot> {
    let file = File::open(path).map_err(|e| match e {
        hdf5_pure::Error::Io(e) => Error::Io(format!("{}: {e}", path.display())),
        e => Error::arg("file", format!("{}: not an HDF5 file: {e}", path.display())),
    })?;
    let r = Reader { file, path };
    let header = r.attrs("Header")?;
    let d = number(header.get("Dimension")).unwrap_or(3.0);
    if !(d == 1.0 || d == 2.0 || d == 3.0) {
        return Err(r.bad(format!("Header/Dimension = {d}, not 1, 2 or 3")));
    }
    let d = d as usize;
    let count = numbers(header.get("NumPart_ThisFile"))
        .and_then(|v| v.first().copied())
        .ok_or_else(|| r.bad("Header has no NumPart_ThisFile"))?;
    if !(count >= 0.0 && count.fract() == 0.0) {
        return Err(r.bad(format!("Header/NumPart_ThisFile[0] = {count}")));
    }
    let n = count as usize;
    let time = number(header.get("Time")).unwrap_or(0.0);
    let corner = numbers(header.get("BoxLowerCorner")).unwrap_or_else(|| vec![0.0; 3]);
    let size = numbers(header.get("BoxSize")).unwrap_or_else(|| vec![1.0; 3]);
    let size = match size.len() {
        1 => vec![size[0]; 3],
        _ => size,
    };
    if corner.len() < d || size.len() < d {
        return Err(r.bad("Header/BoxSize or BoxLowerCorner has fewer entries than axes"));
    }
    let lo = corner[..d].to_vec();
    let hi = (0..d).map(|a| corner[a] + size[a]).collect();

    let position = first_axes(&r.required("Coordinates", n, 3)?, d);
    let velocity = match r.f64s("Velocities", n, 3)? {
        Some(v) => first_axes(&v, d),
        None => vec![0.0; n * d],
    };
    let zeros = || vec![0.0; n];
    let mass = r.required("Masses", n, 1)?;
    let density = r.required("Density", n, 1)?;
    let internal_energy = r.f64s("InternalEnergy", n, 1)?;
    let pressure = r.f64s("Pressure", n, 1)?;
    let id = match r.file.dataset("PartType0/ParticleIDs") {
        Ok(ds) => {
            let ids = ds
                .read_u64()
                .map_err(|e| r.bad(format!("PartType0/ParticleIDs: {e}")))?;
            if ids.len() != n {
                return Err(r.bad(format!(
                    "PartType0/ParticleIDs: {} values, NumPart_ThisFile[0] = {n}",
                    ids.len()
                )));
            }
            ids
        }
        Err(_) => (0..n as u64).collect(),
    };
    let standard = [
        "Coordinates",
        "Velocities",
        "Masses",
        "Density",
        "InternalEnergy",
        "Pressure",
        "SoundSpeeds",
        "SmoothingLength",
        "ParticleIDs",
    ];
    let mut extra = Vec::new();
    let names = r
        .file
        .group("PartType0")
        .and_then(|g| g.datasets())
        .map_err(|e| r.bad(format!("group PartType0: {e}")))?;
    for name in names {
        if !standard.contains(&name.as_str()) {
            if let Some(v) = r.f64s(&name, n, 1)? {
                extra.push((name, v));
            }
        }
    }
    let hydro = r.attrs("HydroScheme").unwrap_or_default();
    let code = r.attrs("Code").unwrap_or_default();
    let parameters = r.attrs("Parameters").unwrap_or_default();
    Ok(Hdf5Snapshot {
        snapshot: Snapshot {
            dimension: d,
            time,
            id,
            position,
            velocity,
            density,
            pressure: pressure.clone().unwrap_or_else(zeros),
            internal_energy: internal_energy.clone().unwrap_or_else(zeros),
            mass,
            smoothing_length: r.f64s("SmoothingLength", n, 1)?.unwrap_or_else(zeros),
            sound_speed: r.f64s("SoundSpeeds", n, 1)?.unwrap_or_else(zeros),
            extra,
        },
        lo,
        hi,
        gamma: number(hydro.get("Adiabatic index")),
        provenance: Provenance {
            scene: text(parameters.get("Scene")),
            scheme: text(hydro.get("Scheme")),
            revision: text(code.get("Git Revision")),
        },
    })
    .and_then(|s| {
        if internal_energy.is_none() && pressure.is_none() {
            return Err(r.bad("missing dataset PartType0/InternalEnergy (or Pressure)"));
        }
        Ok(s)
    })
}

/// Gas particles from an HDF5 file ([`read_hdf5`]) as initial conditions
/// for a `dimension`-D scene, with the CSV reader's rules
/// ([`super::read_particles`]): positions, `Masses` and `Density` required;
/// `InternalEnergy`, or else `Pressure` (e from the gas law); `Velocities`
/// default to 0; ids and smoothing lengths are ignored. Every value must be
/// finite, masses, densities and energies positive; a bad one is named by
/// its dataset and row (counted from 1).
pub fn read_hdf5_particles(path: &Path, dimension: usize, gas: &IdealGas) -> Result<ParticleTable> {
    let file = read_hdf5(path)?;
    let s = &file.snapshot;
    let bad = |reason: String| Error::arg("file", format!("{}: {reason}", path.display()));
    if s.dimension != dimension {
        return Err(bad(format!(
            "Header/Dimension = {}, the scene is {dimension}D",
            s.dimension
        )));
    }
    let has_energy = hdf5_has(path, "PartType0/InternalEnergy");
    let check = |name: &str, values: &[f64], width: usize, positive: bool| -> Result<()> {
        for (k, &x) in values.iter().enumerate() {
            let at = || {
                if width == 1 {
                    format!("PartType0/{name}, row {}", k + 1)
                } else {
                    format!(
                        "PartType0/{name}, row {}, {}",
                        k / width + 1,
                        AXIS_NAMES[k % width]
                    )
                }
            };
            if !x.is_finite() {
                return Err(bad(format!("{}: not finite: {x}", at())));
            }
            if positive && x <= 0.0 {
                return Err(bad(format!("{}: must be positive, got {x}", at())));
            }
        }
        Ok(())
    };
    check("Coordinates", &s.position, dimension, false)?;
    check("Velocities", &s.velocity, dimension, false)?;
    check("Masses", &s.mass, 1, true)?;
    check("Density", &s.density, 1, true)?;
    let internal_energy = if has_energy {
        check("InternalEnergy", &s.internal_energy, 1, true)?;
        s.internal_energy.clone()
    } else {
        check("Pressure", &s.pressure, 1, true)?;
        s.density
            .iter()
            .zip(&s.pressure)
            .map(|(&rho, &p)| gas.internal_energy(rho, p))
            .collect()
    };
    Ok(ParticleTable {
        dimension,
        position: s.position.clone(),
        velocity: s.velocity.clone(),
        mass: s.mass.clone(),
        density: s.density.clone(),
        internal_energy,
    })
}

/// Whether `path` has the dataset `name` (false when it cannot be read).
fn hdf5_has(path: &Path, name: &str) -> bool {
    File::open(path).is_ok_and(|f| f.dataset(name).is_ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot(d: usize) -> Snapshot {
        let n = 5;
        Snapshot {
            dimension: d,
            time: 0.125,
            id: (10..10 + n as u64).collect(),
            position: (0..n * d).map(|k| k as f64 * 0.1 - 0.2).collect(),
            velocity: (0..n * d).map(|k| k as f64 * -0.3).collect(),
            density: vec![1.0, 0.5, 0.25, 2.0, 1.0 / 3.0],
            pressure: vec![1.0, 0.1, 0.2, 0.3, 0.4],
            internal_energy: vec![2.5, 0.5, 2.0, 0.375, 3.0],
            mass: vec![0.01; n],
            smoothing_length: vec![0.02, 0.03, 0.04, 0.05, 0.06],
            sound_speed: vec![1.1, 1.2, 1.3, 1.4, 1.5],
            extra: vec![("alpha".into(), vec![0.1, 0.2, 0.3, 0.4, 0.5])],
        }
    }

    fn provenance() -> Provenance {
        Provenance {
            scene: "tube".into(),
            scheme: "formulation = \"density_energy\"\n".into(),
            revision: "abc123".into(),
        }
    }

    #[test]
    fn round_trip_is_exact_in_every_dimension() {
        let dir = std::env::temp_dir().join(format!("sphgas-hdf5-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for d in 1..=3 {
            let s = snapshot(d);
            let p = provenance();
            let (lo, hi) = (vec![-0.5; d], vec![0.5; d]);
            let header = SnapshotInfo {
                lo: lo.clone(),
                hi: hi.clone(),
                gamma: 1.4,
                provenance: p.clone(),
            };
            let path = dir.join(format!("s{d}.hdf5"));
            write_hdf5_file(&path, &s, &header).unwrap();
            let back = read_hdf5(&path).unwrap();
            assert_eq!(back.snapshot, s, "{d}D");
            assert_eq!((back.lo, back.hi), (lo, hi));
            assert_eq!(back.gamma, Some(1.4));
            assert_eq!(back.provenance, p);
            let table = read_hdf5_particles(&path, d, &IdealGas::new(1.4).unwrap()).unwrap();
            assert_eq!(table.position, s.position);
            assert_eq!(table.internal_energy, s.internal_energy);
            let wrong = read_hdf5_particles(&path, d % 3 + 1, &IdealGas::new(1.4).unwrap());
            assert!(wrong.unwrap_err().to_string().contains("Header/Dimension"));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `io::snapshot_size` (what a run's disk check counts on) is the size
    /// of the file `io::write_snapshot_file` writes, in every format.
    #[test]
    fn snapshot_sizes_are_the_written_files_sizes() {
        let dir = std::env::temp_dir().join(format!("sphgas-sizes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s = snapshot(2);
        let info = SnapshotInfo {
            lo: vec![-0.5; 2],
            hi: vec![0.5; 2],
            gamma: 1.4,
            provenance: provenance(),
        };
        for format in crate::io::Format::ALL {
            let path = dir.join(format!("s.{}", format.extension()));
            crate::io::write_snapshot_file(&path, format, &s, &info).unwrap();
            let size = crate::io::snapshot_size(format, &s, &info).unwrap();
            assert!(size > 100, "{format:?}: {size} B");
            assert_eq!(size, std::fs::metadata(&path).unwrap().len(), "{format:?}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `io::snapshot_size_estimate`: a CSV snapshot of round numbers (the
    /// start of a run) is counted as it will be at full precision; the
    /// binary formats exactly.
    #[test]
    fn size_estimates_count_csv_numbers_at_full_precision() {
        let info = SnapshotInfo {
            lo: vec![-0.5; 2],
            hi: vec![0.5; 2],
            gamma: 1.4,
            provenance: provenance(),
        };
        let developed = snapshot(2);
        let mut start = developed.clone();
        for v in start.position.iter_mut().chain(&mut start.density) {
            *v = (*v * 4.0).round() / 4.0;
        }
        start.velocity.iter_mut().for_each(|v| *v = 0.0);
        let mut full = developed.clone();
        for column in [
            &mut full.position,
            &mut full.velocity,
            &mut full.density,
            &mut full.pressure,
            &mut full.internal_energy,
            &mut full.mass,
            &mut full.smoothing_length,
            &mut full.sound_speed,
            &mut full.extra[0].1,
        ] {
            column
                .iter_mut()
                .for_each(|v| *v = *v * (1.0 + 1.0 / 3.0) - 0.012345);
        }
        for format in crate::io::Format::ALL {
            let size = |s: &Snapshot| crate::io::snapshot_size(format, s, &info).unwrap() as f64;
            let estimate = crate::io::snapshot_size_estimate(format, &start, &info).unwrap() as f64;
            if format == crate::io::Format::Csv {
                // Measured (with the 126 B comment line): 356 B as
                // written at the start, 1089 B at full precision,
                // estimated 1206 B from the start and 1133 B from the
                // full-precision state.
                let again = crate::io::snapshot_size_estimate(format, &full, &info).unwrap() as f64;
                assert!(size(&start) < 0.4 * size(&full));
                assert!(
                    (again / size(&full) - 1.0).abs() < 0.05,
                    "{again} {}",
                    size(&full)
                );
                assert!(
                    estimate >= size(&full) && estimate < 1.15 * size(&full),
                    "{estimate} {}",
                    size(&full)
                );
            } else {
                assert_eq!(estimate, size(&start), "{format:?}");
                assert_eq!(estimate, size(&full), "{format:?}");
            }
        }
    }

    #[test]
    fn bad_values_are_named_by_dataset_and_row() {
        let dir = std::env::temp_dir().join(format!("sphgas-hdf5-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut s = snapshot(2);
        s.density[3] = -1.0;
        let p = provenance();
        let (lo, hi) = ([0.0, 0.0], [1.0, 1.0]);
        let header = SnapshotInfo {
            lo: lo.to_vec(),
            hi: hi.to_vec(),
            gamma: 1.4,
            provenance: p,
        };
        let path = dir.join("bad.hdf5");
        write_hdf5_file(&path, &s, &header).unwrap();
        let e = read_hdf5_particles(&path, 2, &IdealGas::new(1.4).unwrap()).unwrap_err();
        assert!(
            e.to_string()
                .contains("PartType0/Density, row 4: must be positive, got -1"),
            "{e}"
        );
        std::fs::write(&path, b"not hdf5 at all").unwrap();
        let e = read_hdf5(&path).unwrap_err().to_string();
        assert!(e.contains("not an HDF5 file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
