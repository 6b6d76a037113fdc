//! The numeric keys of a model file, addressed by dotted paths with indices
//! (`geometry.base_angle_deg`, `platform.inertia[0][1]`, `legs.per_leg[2].stiffness`), read and
//! changed on the file's value tree, then validated again like any model file.
//!
//! The keys of a file are the numbers it holds after parsing (so defaults such as
//! `platform.center_of_mass` are included, optional keys it does not write are not), except the
//! `[tolerances]` table, which describes sampling, not the hexapod. An off-diagonal inertia
//! entry `platform.inertia[i][j]` (or `base.inertia[i][j]`) is set together with its mirror
//! `[j][i]`: the tensor is symmetric.

use super::file::ModelFile;
use super::{ModelError, Problem};

/// Why a key cannot be read or set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KeyError {
    /// The key names no number of this model file.
    #[error("unknown parameter `{key}`; the numeric keys of this model are: {valid}")]
    Unknown {
        /// The key asked for.
        key: String,
        /// The valid keys, arrays abbreviated (`platform.inertia[0-2][0-2]`).
        valid: String,
    },
    /// The edited file is not a valid model (the message names the key and the problem).
    #[error(transparent)]
    Invalid(#[from] ModelError),
}

/// One step of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

fn steps(path: &str) -> Option<Vec<Step>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() && out.is_empty() {
            return None;
        }
        if !name.is_empty() {
            out.push(Step::Key(name.to_string()));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let end = stripped.find(']')?;
            out.push(Step::Index(stripped[..end].trim().parse().ok()?));
            rest = &stripped[end + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    (!out.is_empty()).then_some(out)
}

fn tree(file: &ModelFile) -> toml::Value {
    // A ModelFile always serialises (plain numbers, strings, arrays, tables).
    toml::Value::try_from(file).unwrap_or(toml::Value::Table(Default::default()))
}

fn walk(value: &toml::Value, prefix: &mut String, out: &mut Vec<String>) {
    match value {
        toml::Value::Float(_) | toml::Value::Integer(_) => out.push(prefix.clone()),
        toml::Value::Table(t) => {
            for (k, v) in t {
                if prefix.is_empty() && k == "tolerances" {
                    continue;
                }
                let len = prefix.len();
                if !prefix.is_empty() {
                    prefix.push('.');
                }
                prefix.push_str(k);
                walk(v, prefix, out);
                prefix.truncate(len);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                let len = prefix.len();
                prefix.push_str(&format!("[{i}]"));
                walk(v, prefix, out);
                prefix.truncate(len);
            }
        }
        _ => {}
    }
}

/// Every numeric key of the file, in the file's order (see the module doc).
pub fn numeric_keys(file: &ModelFile) -> Vec<String> {
    let mut out = Vec::new();
    walk(&tree(file), &mut String::new(), &mut out);
    out
}

/// The keys, with runs of indices written as ranges: `platform.inertia[0-2][0-2]`.
pub fn abbreviated_keys(file: &ModelFile) -> String {
    let mut patterns: Vec<(String, Vec<(usize, usize)>)> = Vec::new();
    for key in numeric_keys(file) {
        let mut pattern = String::new();
        let mut indices = Vec::new();
        let mut chars = key.char_indices().peekable();
        while let Some((_, c)) = chars.next() {
            if c == '[' {
                let mut n = String::new();
                for (_, d) in chars.by_ref() {
                    if d == ']' {
                        break;
                    }
                    n.push(d);
                }
                indices.push(n.parse().unwrap_or(0));
                pattern.push_str("[#]");
            } else {
                pattern.push(c);
            }
        }
        match patterns.iter_mut().find(|(p, _)| *p == pattern) {
            Some((_, ranges)) => {
                for (r, i) in ranges.iter_mut().zip(indices) {
                    *r = (r.0.min(i), r.1.max(i));
                }
            }
            None => patterns.push((pattern, indices.iter().map(|&i| (i, i)).collect())),
        }
    }
    patterns
        .into_iter()
        .map(|(pattern, ranges)| {
            let mut out = String::new();
            let mut ranges = ranges.into_iter();
            for (k, piece) in pattern.split("[#]").enumerate() {
                if k > 0
                    && let Some((lo, hi)) = ranges.next()
                {
                    if lo == hi {
                        out.push_str(&format!("[{lo}]"));
                    } else {
                        out.push_str(&format!("[{lo}-{hi}]"));
                    }
                }
                out.push_str(piece);
            }
            out
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn unknown(file: &ModelFile, key: &str) -> KeyError {
    KeyError::Unknown {
        key: key.to_string(),
        valid: abbreviated_keys(file),
    }
}

fn node<'a>(root: &'a mut toml::Value, path: &[Step]) -> Option<&'a mut toml::Value> {
    let mut v = root;
    for s in path {
        v = match (s, v) {
            (Step::Key(k), toml::Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), toml::Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

/// The value of a numeric key.
pub fn get(file: &ModelFile, key: &str) -> Result<f64, KeyError> {
    let path = steps(key).ok_or_else(|| unknown(file, key))?;
    if matches!(path.first(), Some(Step::Key(k)) if k == "tolerances") {
        return Err(unknown(file, key));
    }
    let mut root = tree(file);
    match node(&mut root, &path) {
        Some(toml::Value::Float(x)) => Ok(*x),
        Some(toml::Value::Integer(i)) => Ok(*i as f64),
        _ => Err(unknown(file, key)),
    }
}

/// Whether `key` is the lower mirror `…inertia[i][j]`, `i > j`, of an inertia entry that
/// [`set`] moves together with `[j][i]`: a parameter already listed as `[j][i]`.
pub fn is_inertia_mirror(key: &str) -> bool {
    matches!(
        steps(key).as_deref(),
        Some([Step::Key(t), Step::Key(n), Step::Index(i), Step::Index(j)])
            if (t == "platform" || t == "base") && n == "inertia" && i > j
    )
}

/// The file with one numeric key changed (and `platform.inertia[j][i]` with `[i][j]`, and the
/// base's alike). The
/// result is parsed again, so a type or finiteness error is reported like any file's; call
/// [`crate::Model::try_from_file`] to validate it physically.
pub fn set(file: &ModelFile, key: &str, value: f64) -> Result<ModelFile, KeyError> {
    let path = steps(key).ok_or_else(|| unknown(file, key))?;
    if matches!(path.first(), Some(Step::Key(k)) if k == "tolerances") {
        return Err(unknown(file, key));
    }
    let mut root = tree(file);
    let mut paths = vec![path.clone()];
    if let [Step::Key(t), Step::Key(n), Step::Index(i), Step::Index(j)] = path.as_slice()
        && (t == "platform" || t == "base")
        && n == "inertia"
        && i != j
    {
        let mut mirror = path.clone();
        mirror[2] = Step::Index(*j);
        mirror[3] = Step::Index(*i);
        paths.push(mirror);
    }
    for p in &paths {
        match node(&mut root, p) {
            Some(v @ (toml::Value::Float(_) | toml::Value::Integer(_))) => {
                *v = toml::Value::Float(value)
            }
            _ => return Err(unknown(file, key)),
        }
    }
    if !value.is_finite() {
        return Err(ModelError::new(key, Problem::NotFinite(value)).into());
    }
    root.try_into::<ModelFile>().map_err(|e| {
        KeyError::Invalid(ModelError::new(
            key,
            Problem::Schema(e.to_string().trim().replace('\n', " ")),
        ))
    })
}

/// The SI unit of a numeric key (`geometry.leg_length`: `m`), from the schema's documented
/// units ([`super::file`]); `""` for a dimensionless key (ratios, loss factors, Poisson's
/// ratio, participation factors).
pub fn unit(key: &str) -> &'static str {
    let Some(path) = steps(key) else {
        return "";
    };
    let names: Vec<&str> = path
        .iter()
        .filter_map(|s| match s {
            Step::Key(k) => Some(k.as_str()),
            Step::Index(_) => None,
        })
        .collect();
    let indices: Vec<usize> = path
        .iter()
        .filter_map(|s| match s {
            Step::Index(i) => Some(*i),
            Step::Key(_) => None,
        })
        .collect();
    let name = names.last().copied().unwrap_or("");
    match name {
        n if n.ends_with("_deg") => "deg",
        n if n.ends_with("_hz") => "Hz",
        n if n.ends_with("_n") => "N",
        n if n.ends_with("_m") => "m",
        "platform_radius" | "base_radius" | "leg_length" | "base_points" | "platform_points"
        | "point" | "center_of_mass" | "attachment_point" | "matrix_point" | "stroke" => "m",
        n if n.ends_with("_bending_stiffness") || n.ends_with("_torsion_stiffness") => "N m/rad",
        "stiffness" => "N/m",
        "youngs_modulus" | "shear_modulus" => "Pa",
        "cross_section" => "m²",
        "second_moment_x" | "second_moment_y" | "torsion_constant" => "m⁴",
        "damping" => "N s/m",
        "preload" => "N",
        "mass" => "kg",
        "inertia" => "kg m²",
        "gravity" | "quasi_static_acceleration" => "m/s²",
        "frequencies_hz" => "Hz",
        "quasi_static_wrench" => match indices.last() {
            Some(i) if *i >= 3 => "N m",
            _ => "N",
        },
        // A leg's 6x6 stiffness: force or moment per translation or rotation.
        "matrix" => match (indices.first().copied(), indices.last().copied()) {
            (Some(i), Some(j)) if i < 3 && j < 3 => "N/m",
            (Some(i), Some(j)) if i >= 3 && j >= 3 => "N m/rad",
            (Some(i), Some(_)) if i < 3 => "N/rad",
            _ => "N",
        },
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::ATHENA_TOML;
    use crate::model::Model;

    fn athena() -> ModelFile {
        ModelFile::from_toml_str(ATHENA_TOML).unwrap()
    }

    #[test]
    fn the_keys_of_the_paper_case() {
        let keys = numeric_keys(&athena());
        for k in [
            "geometry.base_angle_deg",
            "legs.youngs_modulus",
            "platform.mass",
            "platform.inertia[2][2]",
            "platform.center_of_mass[1]",
            "reference.point[0]",
        ] {
            assert!(keys.iter().any(|x| x == k), "{k} not in {keys:?}");
        }
        assert!(!keys.iter().any(|k| k.starts_with("tolerances")));
        let short = abbreviated_keys(&athena());
        assert!(short.contains("platform.inertia[0-2][0-2]"), "{short}");
    }

    #[test]
    fn setting_a_key_changes_the_model() {
        let f = set(&athena(), "geometry.base_angle_deg", 30.0).unwrap();
        assert_eq!(get(&f, "geometry.base_angle_deg").unwrap(), 30.0);
        let (m, _) = Model::try_from_file(&f).unwrap();
        let (p, _) = m.geometry.six_three().unwrap();
        assert!((p.base_angle_rad - 30f64.to_radians()).abs() < 1e-15);
        // Off-diagonal inertia entries move with their mirror.
        let f = set(&athena(), "platform.inertia[0][1]", 0.1).unwrap();
        assert_eq!(get(&f, "platform.inertia[1][0]").unwrap(), 0.1);
        assert!(Model::try_from_file(&f).is_ok());
    }

    #[test]
    fn every_key_of_the_paper_case_has_its_documented_unit() {
        for (key, unit_) in [
            ("geometry.base_angle_deg", "deg"),
            ("geometry.leg_length", "m"),
            ("legs.youngs_modulus", "Pa"),
            ("legs.cross_section", "m²"),
            ("platform.mass", "kg"),
            ("platform.inertia[0][1]", "kg m²"),
            ("platform.center_of_mass[2]", "m"),
            ("legs.joints.base_bending_stiffness", "N m/rad"),
            ("legs.per_leg[2].stiffness", "N/m"),
            ("legs.matrix[0][4]", "N/rad"),
            ("legs.loss_factor", ""),
        ] {
            assert_eq!(unit(key), unit_, "{key}");
        }
    }

    #[test]
    fn unknown_keys_list_the_valid_ones() {
        for bad in [
            "geometry.height",
            "platform.inertia[3][0]",
            "mass",
            "tolerances.mass_rel",
            "a..b",
            "[0]",
        ] {
            let e = set(&athena(), bad, 1.0).unwrap_err();
            let message = e.to_string();
            assert!(message.contains("unknown parameter"), "{message}");
            assert!(message.contains("geometry.leg_length"), "{message}");
        }
    }
}
