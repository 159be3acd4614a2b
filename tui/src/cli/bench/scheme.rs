//! `--scheme` options: `LABEL: key = value; key = value`, the scene's
//! `[scheme]` overridden by TOML lines as `sphgas suite --scheme` does.

use super::bad;
use crate::failure::Failure;
use sphgas::Scene;

/// A `--scheme`: its label and the `[scheme]` lines it overrides (none:
/// the scene's scheme).
#[derive(Clone, Debug, PartialEq)]
pub struct SchemeSpec {
    pub label: String,
    pub overrides: Option<String>,
}

impl SchemeSpec {
    /// `LABEL: key = value; key = value`, `LABEL: default`, `default`, or
    /// lines without a label (then they are the label too). A `;` always
    /// separates lines.
    pub fn parse(spec: &str) -> Result<SchemeSpec, Failure> {
        let spec = spec.trim();
        let (label, body) = match spec.split_once(':') {
            // A colon after an `=` or in a string belongs to a value.
            Some((label, body)) if !label.contains(['=', '"', '\'']) => (label.trim(), body),
            _ => (spec, spec),
        };
        if label.is_empty() {
            return Err(bad(format!("--scheme {spec:?}: no label before the colon")));
        }
        let lines: Vec<&str> = body
            .split(';')
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        Ok(SchemeSpec {
            label: label.to_string(),
            overrides: (!(lines.is_empty() || lines == ["default"])).then(|| lines.join("\n")),
        })
    }

    /// `scene` with this scheme; a bad key is named, under the label.
    pub fn apply(&self, mut scene: Scene) -> Result<Scene, Failure> {
        if let Some(lines) = &self.overrides {
            scene
                .override_scheme(lines)
                .map_err(|e| bad(format!("--scheme {:?}: {}", self.label, Failure::from(e))))?;
        }
        Ok(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scheme_specs_have_a_label_and_toml_lines() {
        let s = SchemeSpec::parse("c4: kernel = \"wendland_c4\"; viscosity.alpha = 0.5").unwrap();
        assert_eq!(s.label, "c4");
        assert_eq!(
            s.overrides.as_deref(),
            Some("kernel = \"wendland_c4\"\nviscosity.alpha = 0.5")
        );
        let d = SchemeSpec::parse("default").unwrap();
        assert_eq!((d.label.as_str(), d.overrides), ("default", None));
        let d = SchemeSpec::parse("scene: default").unwrap();
        assert_eq!((d.label.as_str(), d.overrides), ("scene", None));
        // Without a label the lines name themselves.
        let s = SchemeSpec::parse("energy = \"symmetric\"").unwrap();
        assert_eq!(s.label, "energy = \"symmetric\"");
        assert_eq!(s.overrides.as_deref(), Some("energy = \"symmetric\""));
        assert!(SchemeSpec::parse(": courant = 0.2").is_err());
    }

    #[test]
    fn a_bad_key_is_named_under_its_label() {
        let scene = crate::scene::tests::small_scene(50);
        let s = SchemeSpec::parse("odd: colour = 1").unwrap();
        let e = s.apply(scene.clone()).unwrap_err();
        assert!(e.bad_input);
        assert!(
            e.message
                .starts_with("--scheme \"odd\": scene: `scheme.colour`"),
            "{}",
            e.message
        );
        let s = SchemeSpec::parse("slow: courant = 0.1").unwrap();
        assert_eq!(s.apply(scene).unwrap().scheme.courant, Some(0.1));
    }
}
