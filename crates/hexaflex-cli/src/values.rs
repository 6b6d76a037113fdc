//! Parsing of command-line values: comma-separated numbers and names, and grid axes
//! (`MIN:MAX:COUNT`). Each parser returns a message that names the problem, for clap to print
//! with the option's name.

/// `N` finite numbers separated by commas, e.g. `0.01,0,-0.002`.
pub fn numbers<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers, got {} in `{s}`",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = finite(p)?;
    }
    Ok(out)
}

/// Three numbers (a vector).
pub fn vec3(s: &str) -> Result<[f64; 3], String> {
    numbers::<3>(s)
}

/// Six numbers (leg lengths).
pub fn six(s: &str) -> Result<[f64; 6], String> {
    numbers::<6>(s)
}

/// One finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not a finite number"))
    }
}

/// A comma-separated list of names (one option value, so clap does not treat it as many).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names(pub Vec<String>);

/// Comma-separated names, e.g. `fx,ty,leg1`; none may be empty.
pub fn names(s: &str) -> Result<Names, String> {
    let out: Vec<String> = s.split(',').map(|p| p.trim().to_string()).collect();
    if out.iter().any(String::is_empty) {
        return Err(format!("empty name in `{s}`"));
    }
    Ok(Names(out))
}

/// A grid axis: a single value `V`, or `MIN:MAX:COUNT` (COUNT ≥ 2 values from MIN to MAX).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisSpec {
    /// First value.
    pub min: f64,
    /// Last value.
    pub max: f64,
    /// Number of values.
    pub count: usize,
}

/// Parses an [`AxisSpec`].
pub fn axis(s: &str) -> Result<AxisSpec, String> {
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [v] => {
            let v = finite(v)?;
            Ok(AxisSpec {
                min: v,
                max: v,
                count: 1,
            })
        }
        [min, max, count] => {
            let (min, max) = (finite(min)?, finite(max)?);
            let count: usize = count
                .trim()
                .parse()
                .map_err(|_| format!("count `{count}` is not a whole number"))?;
            if count < 2 {
                return Err(format!(
                    "count must be at least 2 in MIN:MAX:COUNT (got {count}); give a single value for a fixed coordinate"
                ));
            }
            if max <= min {
                return Err(format!("MAX {max} must exceed MIN {min}"));
            }
            Ok(AxisSpec { min, max, count })
        }
        _ => Err(format!("expected VALUE or MIN:MAX:COUNT, got `{s}`")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        assert_eq!(vec3("1, -2,3e-3"), Ok([1.0, -2.0, 3e-3]));
        assert!(vec3("1,2").unwrap_err().contains("expected 3"));
        assert!(vec3("1,x,2").unwrap_err().contains("`x` is not a number"));
        assert!(vec3("1,inf,2").is_err());
        assert_eq!(
            axis("-0.01:0.01:5"),
            Ok(AxisSpec {
                min: -0.01,
                max: 0.01,
                count: 5
            })
        );
        assert!(axis("0:1:1").is_err());
        assert!(axis("1:0:3").is_err());
        assert!(names("fx,,ty").is_err());
    }
}
