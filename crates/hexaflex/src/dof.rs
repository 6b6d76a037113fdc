//! Typed names of the rigid bodies' coordinates ([`Dof`]) and of the loads on them ([`Load`]).
//!
//! # Conventions
//!
//! * A rigid body's six coordinates are its twist `[x, y, z, rx, ry, rz]` at the model's
//!   reference point, in platform axes: translations in m, small rotations in rad.
//! * The loads are the wrench `[fx, fy, fz, tx, ty, tz]` at the same point: forces in N,
//!   moments in N m. Load `k` does work on coordinate `k`.
//! * The platform's are named bare (`x`, `fx`); a free base's carry the prefix `base_`
//!   (`base_x`, `base_fx`).
//! * In a system's coordinate vector ([`crate::system::LinearSystem`]) the platform's six come
//!   first (indices 0 to 5), then a free base's six (6 to 11), then any appendage's modal
//!   coordinates (`{name}_q{j}`, kg^½ m). The modal coordinates are not a rigid body's and have no
//!   `Dof`.
//!
//! Every name a user types (`--input`, `--output`, `--inputs`) is parsed here, so every command
//! accepts the same names and refuses an unknown one with the same line.

use std::fmt;
use std::str::FromStr;

/// The platform's coordinate names, in DOF order.
pub const DOF_NAMES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// The platform's load names, in DOF order.
pub const LOAD_NAMES: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

/// The names of a leg's six DOFs in its own frame `{L}` (`z_L` along the leg), in order.
pub const LEG_DOF_NAMES: [&str; 6] = ["x_L", "y_L", "z_L", "rx_L", "ry_L", "rz_L"];

/// The prefix of a free base's names.
const BASE_PREFIX: &str = "base_";

/// The rigid body a coordinate or load belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Body {
    /// The moving platform.
    Platform,
    /// A free base (a spacecraft's main body).
    Base,
}

impl Body {
    /// Its first coordinate's index in a system's coordinate vector.
    pub const fn offset(self) -> usize {
        match self {
            Body::Platform => 0,
            Body::Base => 6,
        }
    }

    const fn prefix(self) -> &'static str {
        match self {
            Body::Platform => "",
            Body::Base => BASE_PREFIX,
        }
    }
}

/// Why a name is not a coordinate's or a load's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {kind} `{name}` (use one of {}, with `base_` before each for a free base)", .known.join(", "))]
pub struct NameError {
    /// `DOF` or `input`.
    pub kind: &'static str,
    /// The name given.
    pub name: String,
    /// The platform's names of that kind.
    pub known: &'static [&'static str; 6],
}

/// Splits `base_` off a name and finds the rest among `names`.
fn parse(
    name: &str,
    names: &'static [&'static str; 6],
    kind: &'static str,
) -> Result<(Body, usize), NameError> {
    let (body, rest) = match name.strip_prefix(BASE_PREFIX) {
        Some(rest) => (Body::Base, rest),
        None => (Body::Platform, name),
    };
    names
        .iter()
        .position(|n| *n == rest)
        .map(|axis| (body, axis))
        .ok_or_else(|| NameError {
            kind,
            name: name.to_string(),
            known: names,
        })
}

/// One coordinate of a rigid body: a translation (m) or a small rotation (rad) at the
/// reference point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Dof {
    body: Body,
    axis: usize,
}

impl Dof {
    /// The platform's six, in order.
    pub const PLATFORM: [Dof; 6] = Self::of_body(Body::Platform);

    /// A free base's six, in order.
    pub const BASE: [Dof; 6] = Self::of_body(Body::Base);

    const fn of_body(body: Body) -> [Dof; 6] {
        let mut out = [Dof { body, axis: 0 }; 6];
        let mut axis = 1;
        while axis < 6 {
            out[axis].axis = axis;
            axis += 1;
        }
        out
    }

    /// The coordinate at `index` of a system's coordinate vector (module doc), if it is a rigid
    /// body's.
    pub fn of_index(index: usize) -> Option<Self> {
        match index {
            0..6 => Some(Self::PLATFORM[index]),
            6..12 => Some(Self::BASE[index - 6]),
            _ => None,
        }
    }

    /// Its body.
    pub fn body(self) -> Body {
        self.body
    }

    /// Its axis, 0 to 5 (`x` ... `rz`).
    pub fn axis(self) -> usize {
        self.axis
    }

    /// Its index in a system's coordinate vector.
    pub fn index(self) -> usize {
        self.body.offset() + self.axis
    }

    /// Whether it is a rotation.
    pub fn is_rotation(self) -> bool {
        self.axis >= 3
    }

    /// Its name: `x`, `base_rz`.
    pub fn name(self) -> String {
        self.to_string()
    }

    /// The unit of its value: `m` or `rad`.
    pub fn unit(self) -> &'static str {
        if self.is_rotation() { "rad" } else { "m" }
    }

    /// The unit of its rate: `m/s` or `rad/s`.
    pub fn rate_unit(self) -> &'static str {
        if self.is_rotation() { "rad/s" } else { "m/s" }
    }

    /// The load that does work on it: `x` -> `fx`, `base_rz` -> `base_tz`.
    pub const fn load(self) -> Load {
        Load {
            body: self.body,
            axis: self.axis,
        }
    }
}

impl fmt::Display for Dof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.body.prefix(), DOF_NAMES[self.axis])
    }
}

impl FromStr for Dof {
    type Err = NameError;

    fn from_str(s: &str) -> Result<Self, NameError> {
        parse(s, &DOF_NAMES, "DOF").map(|(body, axis)| Dof { body, axis })
    }
}

/// One component of the wrench on a rigid body: a force (N) or a moment (N m) at the reference
/// point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Load {
    body: Body,
    axis: usize,
}

impl Load {
    /// The platform's six, in order.
    pub const PLATFORM: [Load; 6] = {
        let d = Dof::PLATFORM;
        [
            d[0].load(),
            d[1].load(),
            d[2].load(),
            d[3].load(),
            d[4].load(),
            d[5].load(),
        ]
    };

    /// The load on the coordinate at `index` of a system's coordinate vector, if it is a rigid
    /// body's.
    pub fn of_index(index: usize) -> Option<Self> {
        Dof::of_index(index).map(Dof::load)
    }

    /// The coordinate it does work on: `fx` -> `x`, `base_tz` -> `base_rz`.
    pub fn dof(self) -> Dof {
        Dof {
            body: self.body,
            axis: self.axis,
        }
    }

    /// Its body.
    pub fn body(self) -> Body {
        self.body
    }

    /// Its axis, 0 to 5 (`fx` ... `tz`).
    pub fn axis(self) -> usize {
        self.axis
    }

    /// Whether it is a moment.
    pub fn is_moment(self) -> bool {
        self.axis >= 3
    }

    /// Its name: `fx`, `base_tz`.
    pub fn name(self) -> String {
        self.to_string()
    }

    /// Its unit: `N` or `N m`.
    pub fn unit(self) -> &'static str {
        if self.is_moment() { "N m" } else { "N" }
    }
}

impl fmt::Display for Load {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.body.prefix(), LOAD_NAMES[self.axis])
    }
}

impl FromStr for Load {
    type Err = NameError;

    fn from_str(s: &str) -> Result<Self, NameError> {
        parse(s, &LOAD_NAMES, "input").map(|(body, axis)| Load { body, axis })
    }
}

/// The names of the platform's six coordinates and, with `free_base`, of the base's six after
/// them: a system's rigid-body coordinates, in order (module doc).
pub fn rigid_names(free_base: bool) -> impl Iterator<Item = String> {
    let base: &[Dof] = if free_base { &Dof::BASE } else { &[] };
    Dof::PLATFORM.iter().chain(base).map(|d| d.name())
}

/// The unit of a system coordinate named `name` and of its rate: a rigid body's ([`Dof::unit`]),
/// or an appendage's modal coordinate's (kg^½ m, module doc).
pub fn coordinate_units(name: &str) -> (&'static str, &'static str) {
    name.parse::<Dof>()
        .map_or(("kg^0.5 m", "kg^0.5 m/s"), |d| (d.unit(), d.rate_unit()))
}

/// The unit of a frequency response from `input` to `output`: `m/N`, `rad/(N m)`.
pub fn response_unit(input: Load, output: Dof) -> &'static str {
    match (output.is_rotation(), input.is_moment()) {
        (false, false) => "m/N",
        (true, false) => "rad/N",
        (false, true) => "m/(N m)",
        (true, true) => "rad/(N m)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_to_its_value() {
        for d in Dof::PLATFORM.into_iter().chain(Dof::BASE) {
            assert_eq!(d.name().parse::<Dof>(), Ok(d));
            assert_eq!(d.load().name().parse::<Load>(), Ok(d.load()));
            assert_eq!(d.load().dof(), d);
            assert_eq!(Dof::of_index(d.index()), Some(d));
        }
        assert_eq!(Dof::of_index(12), None);
    }

    #[test]
    fn names_indices_and_units_follow_the_conventions() {
        let rz: Dof = "base_rz".parse().unwrap();
        assert_eq!((rz.body(), rz.axis(), rz.index()), (Body::Base, 5, 11));
        assert_eq!((rz.unit(), rz.rate_unit()), ("rad", "rad/s"));
        assert_eq!(rz.load().name(), "base_tz");
        let fy: Load = "fy".parse().unwrap();
        assert_eq!((fy.dof().name(), fy.unit()), ("y".to_string(), "N"));
        assert_eq!(Load::of_index(9).unwrap().unit(), "N m");
        assert_eq!(response_unit(fy, rz), "rad/N");
        assert_eq!(
            response_unit(Load::PLATFORM[3], Dof::PLATFORM[0]),
            "m/(N m)"
        );
        assert_eq!(coordinate_units("base_y"), ("m", "m/s"));
        // A modal coordinate whose name starts like a rotation's is still a modal coordinate.
        assert_eq!(coordinate_units("rotor_q1").0, "kg^0.5 m");
    }

    #[test]
    fn unknown_names_are_refused_with_the_known_ones() {
        let e = "fq".parse::<Load>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown input `fq` (use one of fx, fy, fz, tx, ty, tz, with `base_` before each for a free base)"
        );
        for bad in ["", "base_", "X", "x ", "base_base_x", "leg1", "fx"] {
            assert!(bad.parse::<Dof>().is_err(), "{bad:?}");
        }
    }
}
