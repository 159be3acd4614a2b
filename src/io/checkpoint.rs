//! Checkpoint files: the whole state a step needs, so that a run resumed
//! from one continues bit for bit as if it had not stopped (what goes in is
//! [`crate::sim::Sim::checkpoint_payload`]'s business; this module is the
//! file around it).
//!
//! Layout, every number little-endian:
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `SPHGASCP` |
//! | 4 | byte-order mark 0x01020304 (reads otherwise on a file written big-endian) |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 4 | dimension (1, 2 or 3) |
//! | 8 | payload length in bytes |
//! | 4 | CRC-32 (IEEE) of the payload |
//! | 4 + n | library version that wrote it (length, UTF-8) |
//! | … | payload |
//!
//! A file that is not a checkpoint, was written by another format version,
//! is truncated or corrupted (checksum), or is of another dimension than
//! asked for is refused with [`crate::Error::Checkpoint`] saying which.
//! Writes are atomic: a temporary file in the same directory, flushed and
//! synced, renamed over the target (the previous checkpoint stays intact
//! until the rename).

use super::write_atomic;
use crate::math::Vector;
use crate::{Error, Result};
use std::path::Path;
use std::time::Duration;

pub const MAGIC: [u8; 8] = *b"SPHGASCP";
/// Raised whenever the payload's layout changes; files of another version
/// are refused, not misread.
pub const FORMAT_VERSION: u32 = 1;
const BYTE_ORDER: u32 = 0x0102_0304;
/// Magic, byte order, version, dimension, length, checksum.
const FIXED_HEADER: usize = 8 + 4 + 4 + 4 + 8 + 4;

/// A checkpoint file read and checked: its dimension, the library version
/// that wrote it, and the payload whose checksum matched.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckpointFile {
    pub dimension: usize,
    pub library_version: String,
    pub payload: Vec<u8>,
}

impl CheckpointFile {
    /// The host's text (what the program that wrote the file kept beside
    /// the engine's state, e.g. the CLI's run record): the payload opens
    /// with it. The reason when the payload does not.
    pub fn host_text(&self) -> std::result::Result<String, String> {
        let mut d = Decoder::new(&self.payload);
        d.section("host")?;
        d.str()
    }

    /// The file's bytes: header, then payload.
    pub fn to_bytes(&self) -> Vec<u8> {
        let version = self.library_version.as_bytes();
        let mut out = Vec::with_capacity(FIXED_HEADER + 4 + version.len() + self.payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&BYTE_ORDER.to_le_bytes());
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(self.dimension as u32).to_le_bytes());
        out.extend_from_slice(&(self.payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&self.payload).to_le_bytes());
        out.extend_from_slice(&(version.len() as u32).to_le_bytes());
        out.extend_from_slice(version);
        out.extend_from_slice(&self.payload);
        out
    }

    /// Parse and check a file's bytes (`what` names it in errors).
    pub fn from_bytes(bytes: &[u8], what: &str) -> Result<Self> {
        let bad = |reason: String| Error::checkpoint(what, reason);
        if bytes.len() < 8 || bytes[..8] != MAGIC {
            return Err(bad("not a sphgas checkpoint (no SPHGASCP magic)".into()));
        }
        if bytes.len() < FIXED_HEADER + 4 {
            return Err(bad(format!(
                "truncated: {} bytes, shorter than the header",
                bytes.len()
            )));
        }
        let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        if u32_at(8) != BYTE_ORDER {
            return Err(bad(format!(
                "written with another byte order (mark {:#010x}); this library reads little-endian files",
                u32_at(8)
            )));
        }
        let version = u32_at(12);
        if version != FORMAT_VERSION {
            return Err(bad(format!(
                "format version {version}, this library reads version {FORMAT_VERSION}"
            )));
        }
        let dimension = u32_at(16) as usize;
        if !(1..=3).contains(&dimension) {
            return Err(bad(format!("dimension {dimension} is not 1, 2 or 3")));
        }
        let length = u64::from_le_bytes(bytes[20..28].try_into().unwrap());
        let checksum = u32_at(28);
        let name_length = u32_at(32) as usize;
        let start = (FIXED_HEADER + 4).saturating_add(name_length);
        let expected = (start as u64).saturating_add(length);
        if (bytes.len() as u64) != expected {
            return Err(bad(format!(
                "truncated or padded: {} bytes, the header says {expected}",
                bytes.len()
            )));
        }
        let library_version = String::from_utf8_lossy(&bytes[FIXED_HEADER + 4..start]).into_owned();
        let payload = bytes[start..].to_vec();
        let found = crc32fast::hash(&payload);
        if found != checksum {
            return Err(bad(format!(
                "corrupted: the payload's CRC-32 is {found:#010x}, the header says {checksum:#010x}"
            )));
        }
        Ok(CheckpointFile {
            dimension,
            library_version,
            payload,
        })
    }

    /// Read and check the file at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::checkpoint(path.display().to_string(), e.to_string()))?;
        Self::from_bytes(&bytes, &path.display().to_string())
    }

    /// Write to `path` atomically (see the module doc).
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, &self.to_bytes())
    }
}

/// How often a checkpoint is written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interval {
    /// Wall-clock time: taken after the step that reaches it, the run's
    /// steps unchanged.
    Wall(Duration),
    /// Simulation time: the steps land on every multiple, as on snapshot times.
    Sim(f64),
}

/// As [`parse_interval`] reads it (wall clock in seconds).
impl std::fmt::Display for Interval {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Interval::Wall(d) => write!(f, "{}s", d.as_secs_f64()),
            Interval::Sim(dt) => write!(f, "{dt}"),
        }
    }
}

/// `90s`, `10m`, `2h` (wall clock) or a bare number (simulation time).
pub fn parse_interval(text: &str) -> std::result::Result<Interval, String> {
    let text = text.trim();
    let (number, unit) = match text.char_indices().last() {
        Some((i, c @ ('s' | 'm' | 'h'))) => (&text[..i], Some(c)),
        _ => (text, None),
    };
    let value: f64 = number
        .parse()
        .map_err(|_| format!("`{text}` is not a number, nor one with a unit s, m or h"))?;
    if !(value.is_finite() && value > 0.0) {
        return Err(format!("`{text}` must be positive"));
    }
    Ok(match unit {
        None => Interval::Sim(value),
        Some(u) => {
            let scale = match u {
                's' => 1.0,
                'm' => 60.0,
                _ => 3600.0,
            };
            Interval::Wall(Duration::from_secs_f64(value * scale))
        }
    })
}

/// The first k·dt after `time` (k a whole number; round-off at `time`
/// itself does not count as after).
pub fn next_multiple(dt: f64, time: f64) -> f64 {
    let mut k = (time / dt).floor() + 1.0;
    while k * dt <= time * (1.0 + 1e-12) {
        k += 1.0;
    }
    k * dt
}

/// Appends little-endian values to a payload.
#[derive(Debug, Default)]
pub struct Encoder {
    pub bytes: Vec<u8>,
}

impl Encoder {
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn option_f64(&mut self, v: Option<f64>) {
        self.bool(v.is_some());
        self.f64(v.unwrap_or(0.0));
    }
    pub fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.bytes.extend_from_slice(s.as_bytes());
    }
    /// A section's name: the reader checks it is where it expects it.
    pub fn section(&mut self, name: &str) {
        self.str(name);
    }
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.bytes.extend_from_slice(v);
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        self.bytes.reserve(8 * v.len());
        for &x in v {
            self.f64(x);
        }
    }
    pub fn u64s(&mut self, v: &[u64]) {
        self.u64(v.len() as u64);
        self.bytes.reserve(8 * v.len());
        for &x in v {
            self.u64(x);
        }
    }
    pub fn vector<const D: usize>(&mut self, v: &Vector<D>) {
        for &x in v.iter() {
            self.f64(x);
        }
    }
    pub fn vectors<const D: usize>(&mut self, v: &[Vector<D>]) {
        self.u64(v.len() as u64);
        self.bytes.reserve(8 * D * v.len());
        for x in v {
            self.vector(x);
        }
    }
}

/// Reads what [`Encoder`] wrote, in the same order; running out of bytes
/// or meeting an unexpected section is an error that names the section.
#[derive(Debug)]
pub struct Decoder<'a> {
    bytes: &'a [u8],
    at: usize,
    section: String,
}

impl<'a> Decoder<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Decoder {
            bytes,
            at: 0,
            section: "start".into(),
        }
    }

    /// An error in the current section.
    pub fn error(&self, reason: impl std::fmt::Display) -> String {
        format!("section `{}`: {reason}", self.section)
    }

    fn take(&mut self, n: usize) -> std::result::Result<&'a [u8], String> {
        if self.bytes.len() - self.at < n {
            return Err(self.error("ends early"));
        }
        let out = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }

    pub fn u8(&mut self) -> std::result::Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    pub fn bool(&mut self) -> std::result::Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(self.error(format!("{v} is not a flag"))),
        }
    }
    pub fn u32(&mut self) -> std::result::Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn u64(&mut self) -> std::result::Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn f64(&mut self) -> std::result::Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn option_f64(&mut self) -> std::result::Result<Option<f64>, String> {
        let some = self.bool()?;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    /// A length that must fit the bytes left, `size` bytes an element.
    fn length(&mut self, size: usize) -> std::result::Result<usize, String> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.saturating_mul(size as u64) > left {
            return Err(self.error(format!("a length of {n} runs past the end")));
        }
        Ok(n as usize)
    }
    pub fn str(&mut self) -> std::result::Result<String, String> {
        let n = self.length(1)?;
        let raw = self.take(n)?;
        String::from_utf8(raw.to_vec()).map_err(|_| self.error("text is not UTF-8"))
    }
    /// Enter section `name`: the next thing in the payload must be its name.
    pub fn section(&mut self, name: &str) -> std::result::Result<(), String> {
        let found = self.str()?;
        if found != name {
            return Err(self.error(format!("expected section `{name}`, found `{found}`")));
        }
        self.section = name.into();
        Ok(())
    }
    pub fn bytes(&mut self) -> std::result::Result<Vec<u8>, String> {
        let n = self.length(1)?;
        Ok(self.take(n)?.to_vec())
    }
    pub fn f64s(&mut self) -> std::result::Result<Vec<f64>, String> {
        let n = self.length(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn u64s(&mut self) -> std::result::Result<Vec<u64>, String> {
        let n = self.length(8)?;
        (0..n).map(|_| self.u64()).collect()
    }
    pub fn vector<const D: usize>(&mut self) -> std::result::Result<Vector<D>, String> {
        let mut v = Vector::<D>::zeros();
        for a in 0..D {
            v[a] = self.f64()?;
        }
        Ok(v)
    }
    pub fn vectors<const D: usize>(&mut self) -> std::result::Result<Vec<Vector<D>>, String> {
        let n = self.length(8 * D)?;
        (0..n).map(|_| self.vector()).collect()
    }
    /// A column of `n` values, or an error naming `what`.
    pub fn column_of<T>(
        &mut self,
        what: &str,
        n: usize,
        read: impl FnOnce(&mut Self) -> std::result::Result<Vec<T>, String>,
    ) -> std::result::Result<Vec<T>, String> {
        let v = read(self)?;
        if v.len() != n {
            return Err(self.error(format!("{what} has {} rows, expected {n}", v.len())));
        }
        Ok(v)
    }
    /// Everything was read.
    pub fn finish(&self) -> std::result::Result<(), String> {
        if self.at != self.bytes.len() {
            return Err(self.error(format!("{} bytes left over", self.bytes.len() - self.at)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> CheckpointFile {
        let mut e = Encoder::default();
        e.section("a");
        e.f64s(&[1.0, -2.5, f64::MIN_POSITIVE]);
        e.str("scene");
        CheckpointFile {
            dimension: 2,
            library_version: "0.1.0".into(),
            payload: e.bytes,
        }
    }

    #[test]
    fn a_file_reads_back_what_was_written() {
        let f = file();
        let back = CheckpointFile::from_bytes(&f.to_bytes(), "x").unwrap();
        assert_eq!(back, f);
        let mut d = Decoder::new(&back.payload);
        d.section("a").unwrap();
        assert_eq!(d.f64s().unwrap(), vec![1.0, -2.5, f64::MIN_POSITIVE]);
        assert_eq!(d.str().unwrap(), "scene");
        d.finish().unwrap();
    }

    fn refusal(bytes: &[u8]) -> String {
        CheckpointFile::from_bytes(bytes, "ck")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn damaged_files_are_refused_with_the_reason() {
        let good = file().to_bytes();
        assert!(refusal(b"id,x\n1,2\n").contains("not a sphgas checkpoint"));
        let short = &good[..good.len() - 3];
        assert!(refusal(short).contains("truncated"), "{}", refusal(short));
        let mut flipped = good.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 0x10;
        assert!(refusal(&flipped).contains("corrupted"));
        let mut version = good.clone();
        version[12] = 9;
        assert!(refusal(&version).contains("format version 9"));
        let mut order = good.clone();
        order[8..12].copy_from_slice(&BYTE_ORDER.to_be_bytes());
        assert!(refusal(&order).contains("byte order"));
        let mut dim = good;
        dim[16] = 4;
        assert!(refusal(&dim).contains("dimension 4"));
    }

    #[test]
    fn a_decoder_names_the_section_it_ran_out_in() {
        let mut e = Encoder::default();
        e.section("particles");
        e.u64(1000);
        let mut d = Decoder::new(&e.bytes);
        d.section("particles").unwrap();
        let err = d.f64s().unwrap_err();
        assert!(
            err.contains("`particles`") && err.contains("past the end"),
            "{err}"
        );
        let mut d = Decoder::new(&e.bytes);
        assert!(d
            .section("rates")
            .unwrap_err()
            .contains("expected section `rates`"));
    }

    #[test]
    fn an_atomic_write_replaces_the_file_whole() {
        let dir = std::env::temp_dir().join(format!("sphgas-ck-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.ckpt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "no temporary file left behind");
        let missing = dir.join("no/such/dir/c.ckpt");
        assert!(write_atomic(&missing, b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
