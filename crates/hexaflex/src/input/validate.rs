//! Validation of a parsed [`ModelFile`] into a typed [`Model`]: required keys per kind,
//! positivity, geometry, inertia and the stiffness's rank. The legs' physics beyond the axial
//! term, the loads and the damping are checked in [`super::leg_physics`].

use super::file::{
    AppendageTable, BaseKind, BaseTable, GeometryKind, GeometryTable, LegKind, LegTable, ModelFile,
    RequirementsTable, StrutBodyTable, StrutTable, TolerancesTable,
};
use super::leg_physics::{self, LegContext};
use super::{ModelError, Problem, Resolver, Warning};
use crate::geometry::{Geometry, GeometryError, LEG_COUNT, SixThree};
use crate::inertia::{RigidBody, check_inertia};
use crate::leg::{AxialStiffness, LegProperties, StrutBody, StrutMass};
use crate::limits::LegLimits;
use crate::math::{Mat3, Vec3, Vec6};
use crate::model::{
    Appendage, Base, LEG_TERM_TOLERANCE_KEYS, Model, Requirements, TOLERANCE_KEYS, Tolerances,
};
use crate::stiffness::check_restrains_all_motions;

/// The name given to a model whose file has no `name`.
const DEFAULT_NAME: &str = "unnamed hexapod";

pub(super) fn validate(
    file: &ModelFile,
    resolve: &Resolver<'_>,
) -> Result<(Model, Vec<Warning>), ModelError> {
    let mut warnings = Vec::new();
    let geometry = validate_geometry(&file.geometry)?;
    let mut context = LegContext::new(&geometry, resolve);
    let mut legs = validate_legs(&file.legs, &mut context)?;
    warnings.append(&mut context.warnings);
    let platform = validate_body(
        "platform",
        file.platform.mass,
        &file.platform.inertia,
        file.platform.center_of_mass,
        &mut warnings,
    )?;
    validate_struts(&file.legs, platform.mass_kg, &mut legs, &mut warnings)?;
    let base = validate_base(&file.base, &mut warnings)?;
    let reference_m = Vec3::from(file.reference.point);
    let tolerances = file
        .tolerances
        .as_ref()
        .map_or(Ok(Tolerances::default()), validate_tolerances)?;
    let limits = validate_limits(&file.legs, &geometry)?;
    let appendages = validate_appendages(&file.appendages, &base, &reference_m)?;
    let requirements = validate_requirements(file.requirements.as_ref(), &appendages)?;
    let gravity_m_per_s2 = leg_physics::gravity(&file.environment, &base)?;
    let modal_damping = leg_physics::modal_ratios(&file.damping)?;
    let model = Model {
        name: file
            .name
            .clone()
            .unwrap_or_else(|| DEFAULT_NAME.to_string()),
        geometry,
        legs,
        platform,
        reference_m,
        base,
        limits,
        appendages,
        requirements,
        gravity_m_per_s2,
        modal_damping,
        tolerances,
    };
    // The elastic stiffness; for axial legs exactly the core model's axial K.
    let elastic = model.elastic_stiffness();
    if elastic.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::new(
            "geometry",
            Problem::Invalid(
                "the stiffness matrix overflows the floating-point range (about 1e308): a coordinate, a leg stiffness or the reference point is too large".into(),
            ),
        ));
    }
    // Whether the legs restrain the platform does not depend on where K is expressed: checked
    // at the attachment points' centroid, so that a far reference point is not "singular".
    let centroid = model
        .geometry
        .legs()
        .iter()
        .flat_map(|l| [l.base_point_m, l.platform_point_m])
        .sum::<Vec3>()
        / (2 * LEG_COUNT) as f64;
    check_restrains_all_motions(
        &crate::math::transport_matrix(&elastic, &(reference_m - centroid)),
        model.geometry.length_scale_m(&centroid),
    )
    .map_err(|e| ModelError::new("geometry", e))?;
    // K and M at a point r from the hexapod carry terms of order (r / size)^2 times those at
    // the hexapod: beyond 1e5 sizes (a ratio of 1e10) their eigenproblem is no longer solved
    // to a meaningful accuracy in double precision, so such a point is refused, not solved.
    let size = model.geometry.length_scale_m(&centroid);
    let distance = (reference_m - centroid).norm();
    if distance > MAX_REFERENCE_DISTANCE * size {
        return Err(ModelError::new(
            "reference.point",
            Problem::Invalid(format!(
                "{distance:.3e} m from the attachment points, more than {MAX_REFERENCE_DISTANCE:.0e} times the hexapod's size ({size:.3e} m): K and M there are too ill-conditioned to solve; express them at a point near the hexapod"
            )),
        ));
    }
    leg_physics::check_loads(&model, &file.legs, &mut warnings)?;
    leg_physics::check_damping(&model, file)?;
    Ok((model, warnings))
}

/// The farthest reference point, in multiples of the hexapod's size (see `validate`).
const MAX_REFERENCE_DISTANCE: f64 = 1e5;

/// A required positive number.
pub(super) fn positive(key: &str, value: Option<f64>, why: &str) -> Result<f64, ModelError> {
    let v = value.ok_or_else(|| ModelError::new(key, Problem::Missing(why.to_string())))?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(ModelError::new(key, Problem::NotPositive(v)))
    }
}

/// A key that must be absent for the given reason.
pub(super) fn absent<T>(key: &str, value: &Option<T>, why: &str) -> Result<(), ModelError> {
    match value {
        Some(_) => Err(ModelError::new(key, Problem::NotAllowed(why.to_string()))),
        None => Ok(()),
    }
}

fn validate_geometry(g: &GeometryTable) -> Result<Geometry, ModelError> {
    match g.kind {
        GeometryKind::SixThree => {
            let why = "required when geometry.kind = \"six-three\"";
            let not = "only with geometry.kind = \"points\"";
            absent("geometry.base_points", &g.base_points, not)?;
            absent("geometry.platform_points", &g.platform_points, not)?;
            let params = SixThree {
                platform_radius_m: positive("geometry.platform_radius", g.platform_radius, why)?,
                base_radius_m: positive("geometry.base_radius", g.base_radius, why)?,
                base_angle_rad: positive("geometry.base_angle_deg", g.base_angle_deg, why)?
                    .to_radians(),
                leg_length_m: positive("geometry.leg_length", g.leg_length, why)?,
            };
            Geometry::try_six_three(params).map_err(|e| {
                let key = match e {
                    GeometryError::BaseAngleOutOfRange { .. } => {
                        "geometry.base_angle_deg".to_string()
                    }
                    GeometryError::LegTooShort { .. } => "geometry.leg_length".to_string(),
                    GeometryError::CoincidentPoints { leg } => {
                        format!("geometry.platform_points[{}]", leg - 1)
                    }
                };
                ModelError::new(key, e)
            })
        }
        GeometryKind::Points => {
            let not = "only with geometry.kind = \"six-three\"";
            absent("geometry.platform_radius", &g.platform_radius, not)?;
            absent("geometry.base_radius", &g.base_radius, not)?;
            absent("geometry.base_angle_deg", &g.base_angle_deg, not)?;
            absent("geometry.leg_length", &g.leg_length, not)?;
            let base = six_points("geometry.base_points", &g.base_points)?;
            let platform = six_points("geometry.platform_points", &g.platform_points)?;
            Geometry::try_from_points(base, platform).map_err(|e| {
                let key = match e {
                    GeometryError::CoincidentPoints { leg } => {
                        format!("geometry.platform_points[{}]", leg - 1)
                    }
                    _ => "geometry".to_string(),
                };
                ModelError::new(key, e)
            })
        }
    }
}

fn six_points(key: &str, points: &Option<Vec<[f64; 3]>>) -> Result<[Vec3; LEG_COUNT], ModelError> {
    let points = points.as_ref().ok_or_else(|| {
        ModelError::new(
            key,
            Problem::Missing("required when geometry.kind = \"points\"".into()),
        )
    })?;
    if points.len() != LEG_COUNT {
        return Err(ModelError::new(
            key,
            Problem::Count {
                expected: LEG_COUNT,
                got: points.len(),
            },
        ));
    }
    Ok(std::array::from_fn(|i| Vec3::from(points[i])))
}

fn validate_legs(
    legs: &LegTable,
    context: &mut LegContext<'_>,
) -> Result<[LegProperties; LEG_COUNT], ModelError> {
    let Some(entries) = &legs.per_leg else {
        let props = validate_leg("legs", legs, &LegTable::default(), None, context)?;
        return Ok([props; LEG_COUNT]);
    };
    if entries.len() != LEG_COUNT {
        return Err(ModelError::new(
            "legs.per_leg",
            Problem::Count {
                expected: LEG_COUNT,
                got: entries.len(),
            },
        ));
    }
    let mut out = Vec::with_capacity(LEG_COUNT);
    for (i, entry) in entries.iter().enumerate() {
        let key = format!("legs.per_leg[{i}]");
        absent(
            &format!("{key}.per_leg"),
            &entry.per_leg,
            "per_leg entries cannot nest",
        )?;
        out.push(validate_leg(&key, entry, legs, Some(i), context)?);
    }
    Ok(std::array::from_fn(|i| out[i]))
}

/// One leg from its own table `entry` (at `key`), falling back on the shared `[legs]` table;
/// `leg` is its index for a `per_leg` entry, `None` when `[legs]` applies to all six.
fn validate_leg(
    key: &str,
    entry: &LegTable,
    shared: &LegTable,
    leg: Option<usize>,
    context: &mut LegContext<'_>,
) -> Result<LegProperties, ModelError> {
    let own_axial = entry.stiffness.is_some();
    let own_beam = entry.youngs_modulus.is_some() || entry.cross_section.is_some();
    let own_other = leg_physics::own_kind(entry);
    let kind = match (entry.kind, own_axial, own_beam, own_other) {
        (Some(kind), _, _, _) => kind,
        (None, true, true, _) => {
            return Err(ModelError::new(
                format!("{key}.stiffness"),
                Problem::NotAllowed("give `stiffness` (axial) or `youngs_modulus` and `cross_section` (beam), not both".into()),
            ));
        }
        (None, true, false, None) => LegKind::Axial,
        (None, false, true, None) => LegKind::Beam,
        (None, false, false, Some(kind)) => kind,
        (None, _, _, Some(_)) => {
            return Err(ModelError::new(
                key,
                Problem::NotAllowed("give one of `stiffness` (axial), `youngs_modulus` and `cross_section` (beam), `matrix` or `modal_summary`".into()),
            ));
        }
        (None, false, false, None) => shared.kind.ok_or_else(|| {
            ModelError::new(
                "legs.kind",
                Problem::Missing("\"axial\", \"beam\", \"matrix\" or \"modal-summary\"".into()),
            )
        })?,
    };
    // A value from the leg's own table, else from [legs]; the key names where it came from.
    let pick = |name: &str, own: Option<f64>, common: Option<f64>| match (own, common) {
        (Some(v), _) => (format!("{key}.{name}"), Some(v)),
        (None, v) => (format!("legs.{name}"), v),
    };
    let axial = match kind {
        LegKind::Axial => {
            let not = "only with kind = \"beam\"";
            absent(&format!("{key}.youngs_modulus"), &entry.youngs_modulus, not)?;
            absent(&format!("{key}.cross_section"), &entry.cross_section, not)?;
            let (k, v) = pick("stiffness", entry.stiffness, shared.stiffness);
            AxialStiffness::Direct {
                stiffness_n_per_m: positive(&k, v, "required for axial legs (N/m)")?,
            }
        }
        LegKind::Beam => {
            absent(
                &format!("{key}.stiffness"),
                &entry.stiffness,
                "only with kind = \"axial\"",
            )?;
            let (ke, e) = pick(
                "youngs_modulus",
                entry.youngs_modulus,
                shared.youngs_modulus,
            );
            let (ka, a) = pick("cross_section", entry.cross_section, shared.cross_section);
            AxialStiffness::Beam {
                youngs_modulus_pa: positive(&ke, e, "required for beam legs (Pa)")?,
                cross_section_m2: positive(&ka, a, "required for beam legs (m^2)")?,
            }
        }
        LegKind::Matrix | LegKind::ModalSummary => {
            let not = "not with a leg given as a matrix or a modal summary";
            absent(&format!("{key}.stiffness"), &entry.stiffness, not)?;
            absent(&format!("{key}.youngs_modulus"), &entry.youngs_modulus, not)?;
            absent(&format!("{key}.cross_section"), &entry.cross_section, not)?;
            // Replaced by the matrix's axial term below.
            AxialStiffness::Direct {
                stiffness_n_per_m: 0.0,
            }
        }
    };
    let (axial, elastic) = leg_physics::elastic(key, entry, shared, kind, axial, leg, context)?;
    let (kl, loss) = pick("loss_factor", entry.loss_factor, shared.loss_factor);
    let loss_factor = leg_physics::loss_factor(&kl, loss)?;
    let (kd, damping) = pick("damping", entry.damping, shared.damping);
    let damping_n_s_per_m = damping.unwrap_or(0.0);
    if damping_n_s_per_m < 0.0 {
        return Err(ModelError::new(kd, Problem::Negative(damping_n_s_per_m)));
    }
    let (_, preload) = pick("preload", entry.preload, shared.preload);
    Ok(LegProperties {
        axial,
        damping_n_s_per_m,
        preload_n: preload.unwrap_or(0.0),
        elastic,
        loss_factor,
        strut: crate::leg::StrutMass::Massless,
    })
}

/// A rigid body's `mass`, `inertia` and `center_of_mass` under the table `table`.
fn validate_body(
    table: &str,
    mass: f64,
    inertia: &[[f64; 3]; 3],
    center_of_mass: [f64; 3],
    warnings: &mut Vec<Warning>,
) -> Result<RigidBody, ModelError> {
    let mass_kg = positive(&format!("{table}.mass"), Some(mass), "")?;
    let key = format!("{table}.inertia");
    let inertia = Mat3::from_fn(|i, j| inertia[i][j]);
    if let Some(w) = check_inertia(&inertia).map_err(|e| ModelError::new(&key, e))? {
        warnings.push(Warning {
            key,
            message: w.to_string(),
        });
    }
    Ok(RigidBody {
        mass_kg,
        inertia_kg_m2: (inertia + inertia.transpose()) * 0.5,
        center_of_mass_m: Vec3::from(center_of_mass),
    })
}

/// Each leg's `strut` table (its own, else the shared `[legs.strut]`) into its strut mass.
fn validate_struts(
    legs: &LegTable,
    platform_mass_kg: f64,
    out: &mut [LegProperties; LEG_COUNT],
    warnings: &mut Vec<Warning>,
) -> Result<(), ModelError> {
    for (i, props) in out.iter_mut().enumerate() {
        let own = legs
            .per_leg
            .as_ref()
            .and_then(|e| e.get(i))
            .and_then(|e| e.strut.as_ref());
        let (key, table) = match (own, &legs.strut) {
            (Some(t), _) => (format!("legs.per_leg[{i}].strut"), t),
            (None, Some(t)) => ("legs.strut".to_string(), t),
            (None, None) => continue,
        };
        props.strut = validate_strut(&key, table, platform_mass_kg, warnings)?;
    }
    Ok(())
}

fn validate_strut(
    key: &str,
    t: &StrutTable,
    platform_mass_kg: f64,
    warnings: &mut Vec<Warning>,
) -> Result<StrutMass, ModelError> {
    let given = [
        t.mass.is_some(),
        t.mass_ratio.is_some(),
        t.lower.is_some() || t.upper.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() > 1 {
        return Err(ModelError::new(
            key,
            Problem::NotAllowed("give one of `mass`, `mass_ratio`, or `lower` and `upper`".into()),
        ));
    }
    if let Some(mass_kg) = t.mass {
        if mass_kg < 0.0 {
            return Err(ModelError::new(
                format!("{key}.mass"),
                Problem::Negative(mass_kg),
            ));
        }
        return Ok(if mass_kg == 0.0 {
            StrutMass::Massless
        } else {
            StrutMass::SlenderRods { mass_kg }
        });
    }
    if let Some(ratio) = t.mass_ratio {
        if !(ratio > 0.0 && ratio <= 1.0) {
            return Err(ModelError::new(
                format!("{key}.mass_ratio"),
                Problem::OutOfRange {
                    range: "(0, 1]",
                    got: ratio,
                },
            ));
        }
        return Ok(StrutMass::SlenderRods {
            mass_kg: ratio * platform_mass_kg,
        });
    }
    let body = |name: &str, b: &Option<StrutBodyTable>, warnings: &mut Vec<Warning>| {
        let b = b.as_ref().ok_or_else(|| {
            ModelError::new(
                format!("{key}.{name}"),
                Problem::Missing("`lower` and `upper` go together".into()),
            )
        })?;
        let body = validate_body(
            &format!("{key}.{name}"),
            b.mass,
            &b.inertia,
            b.center_of_mass,
            warnings,
        )?;
        Ok::<_, ModelError>(StrutBody {
            mass_kg: body.mass_kg,
            inertia_kg_m2: body.inertia_kg_m2,
            center_of_mass_m: body.center_of_mass_m,
        })
    };
    if t.lower.is_none() && t.upper.is_none() {
        return Ok(StrutMass::Massless);
    }
    Ok(StrutMass::Bodies {
        lower: body("lower", &t.lower, warnings)?,
        upper: body("upper", &t.upper, warnings)?,
    })
}

fn validate_base(b: &BaseTable, warnings: &mut Vec<Warning>) -> Result<Base, ModelError> {
    match b.kind {
        BaseKind::Fixed => {
            let not = "only with base.kind = \"free\"";
            absent("base.mass", &b.mass, not)?;
            absent("base.inertia", &b.inertia, not)?;
            absent("base.center_of_mass", &b.center_of_mass, not)?;
            Ok(Base::Fixed)
        }
        BaseKind::Free => {
            let why = "required when base.kind = \"free\"";
            let mass = b
                .mass
                .ok_or_else(|| ModelError::new("base.mass", Problem::Missing(why.into())))?;
            let inertia = b
                .inertia
                .ok_or_else(|| ModelError::new("base.inertia", Problem::Missing(why.into())))?;
            validate_body(
                "base",
                mass,
                &inertia,
                b.center_of_mass.unwrap_or_default(),
                warnings,
            )
            .map(Base::Free)
        }
    }
}

/// Each leg's stroke and joint limits, from its `per_leg` entry or the shared `[legs]` table.
fn validate_limits(
    legs: &LegTable,
    geometry: &Geometry,
) -> Result<[LegLimits; LEG_COUNT], ModelError> {
    let mut out = [LegLimits::default(); LEG_COUNT];
    for (i, lim) in out.iter_mut().enumerate() {
        let entry = legs.per_leg.as_ref().and_then(|e| e.get(i));
        let pick = |name: &str, own: Option<f64>, shared: Option<f64>| match own {
            Some(v) => (format!("legs.per_leg[{i}].{name}"), Some(v)),
            None => (format!("legs.{name}"), shared),
        };
        let (key, stroke) = match entry.and_then(|e| e.stroke) {
            Some(s) => (format!("legs.per_leg[{i}].stroke"), Some(s)),
            None => ("legs.stroke".to_string(), legs.stroke),
        };
        if let Some([min_m, max_m]) = stroke {
            let home_m = geometry.legs()[i].length_m;
            if !(min_m <= 0.0 && max_m >= 0.0 && min_m < max_m) {
                return Err(ModelError::new(
                    key,
                    Problem::Invalid(format!(
                        "stroke [{min_m}, {max_m}] m must be [min, max] changes of the leg length with min <= 0 <= max and min < max (the home pose is inside)"
                    )),
                ));
            }
            if min_m <= -home_m {
                return Err(ModelError::new(
                    key,
                    Problem::Invalid(format!(
                        "stroke minimum {min_m} m would shorten leg {} (home length {home_m:.6} m) to nothing",
                        i + 1
                    )),
                ));
            }
            lim.stroke_m = Some((min_m, max_m));
        }
        for (name, own, shared, slot) in [
            (
                "max_base_joint_angle_deg",
                entry.and_then(|e| e.max_base_joint_angle_deg),
                legs.max_base_joint_angle_deg,
                &mut lim.max_base_joint_angle_rad,
            ),
            (
                "max_platform_joint_angle_deg",
                entry.and_then(|e| e.max_platform_joint_angle_deg),
                legs.max_platform_joint_angle_deg,
                &mut lim.max_platform_joint_angle_rad,
            ),
        ] {
            let (key, value) = pick(name, own, shared);
            if let Some(deg) = value {
                if !(deg > 0.0 && deg < 180.0) {
                    return Err(ModelError::new(
                        key,
                        Problem::Invalid(format!(
                            "joint angle limit {deg} deg must lie strictly between 0 and 180 deg"
                        )),
                    ));
                }
                *slot = Some(deg.to_radians());
            }
        }
    }
    Ok(out)
}

/// The `[[appendages]]` entries: modal data checked, shapes consistent, and the main body's
/// residual mass positive definite.
fn validate_appendages(
    tables: &[AppendageTable],
    base: &Base,
    reference_m: &Vec3,
) -> Result<Vec<Appendage>, ModelError> {
    if tables.is_empty() {
        return Ok(Vec::new());
    }
    let Base::Free(body) = base else {
        return Err(ModelError::new(
            "appendages",
            Problem::NotAllowed(
                "appendages are carried by a free main body: set base.kind = \"free\"".into(),
            ),
        ));
    };
    let mut out: Vec<Appendage> = Vec::with_capacity(tables.len());
    for (k, t) in tables.iter().enumerate() {
        let key = format!("appendages[{k}]");
        let name = t
            .name
            .clone()
            .unwrap_or_else(|| format!("appendage{}", k + 1));
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(ModelError::new(
                format!("{key}.name"),
                Problem::Invalid(format!(
                    "name `{name}` must be non-empty letters, digits, `_` or `-` (it names the appendage's DOFs)"
                )),
            ));
        }
        if out.iter().any(|a| a.name == name) {
            return Err(ModelError::new(
                format!("{key}.name"),
                Problem::Invalid(format!("name `{name}` is used by another appendage")),
            ));
        }
        let n = t.frequencies_hz.len();
        if n == 0 {
            return Err(ModelError::new(
                format!("{key}.frequencies_hz"),
                Problem::Invalid("needs at least one mode".into()),
            ));
        }
        for (j, &f) in t.frequencies_hz.iter().enumerate() {
            if f <= 0.0 {
                return Err(ModelError::new(
                    format!("{key}.frequencies_hz[{j}]"),
                    Problem::Invalid(format!(
                        "appendage frequency must be positive (got {f} Hz): a cantilevered appendage has no rigid-body mode"
                    )),
                ));
            }
        }
        let damping = t.damping_ratios.clone().unwrap_or_else(|| vec![0.0; n]);
        if damping.len() != n {
            return Err(ModelError::new(
                format!("{key}.damping_ratios"),
                Problem::Invalid(format!(
                    "needs one damping ratio per mode: {n} (got {})",
                    damping.len()
                )),
            ));
        }
        for (j, &z) in damping.iter().enumerate() {
            if z < 0.0 {
                return Err(ModelError::new(
                    format!("{key}.damping_ratios[{j}]"),
                    Problem::Negative(z),
                ));
            }
        }
        let shape_error = |got: String| {
            ModelError::new(
                format!("{key}.participation"),
                Problem::Invalid(format!(
                    "participation matrix must be 6x{n} (six rows x, y, z, rx, ry, rz of one entry per mode), got {got}"
                )),
            )
        };
        let p = &t.participation;
        if p.len() != 6 {
            return Err(shape_error(format!("{} rows", p.len())));
        }
        if let Some((r, row)) = p.iter().enumerate().find(|(_, row)| row.len() != n) {
            return Err(shape_error(format!(
                "{} entries in row {}",
                row.len(),
                r + 1
            )));
        }
        out.push(Appendage {
            name,
            attachment_point_m: Vec3::from(t.attachment_point),
            frequencies_hz: t.frequencies_hz.clone(),
            damping_ratios: damping,
            participation: nalgebra::DMatrix::from_fn(6, n, |r, c| p[r][c]),
        });
    }
    // The main body without the appendages' modal masses must keep a positive mass matrix.
    let mut residual = crate::math::to_dynamic(&body.mass_matrix_at(reference_m));
    for a in &out {
        let l = a.participation_at(reference_m);
        residual -= &l * l.transpose();
    }
    if residual.cholesky().is_none() {
        return Err(ModelError::new(
            "appendages",
            Problem::Invalid(
                "the appendages' modal masses exceed the main body's: base.mass and base.inertia must include the appendages (M_B - L L^T must stay positive definite)".into(),
            ),
        ));
    }
    Ok(out)
}

fn validate_requirements(
    table: Option<&RequirementsTable>,
    appendages: &[Appendage],
) -> Result<Requirements, ModelError> {
    let Some(t) = table else {
        return Ok(Requirements::default());
    };
    let pos = |name: &str, v: Option<f64>| -> Result<Option<f64>, ModelError> {
        match v {
            Some(x) if x <= 0.0 => Err(ModelError::new(
                format!("requirements.{name}"),
                Problem::NotPositive(x),
            )),
            _ => Ok(v),
        }
    };
    let r = Requirements {
        min_first_frequency_hz: pos("min_first_frequency_hz", t.min_first_frequency_hz)?,
        max_leg_force_n: pos("max_leg_force_n", t.max_leg_force_n)?,
        max_leg_deflection_m: pos("max_leg_deflection_m", t.max_leg_deflection_m)?,
        quasi_static_acceleration_m_per_s2: Vec3::from(
            t.quasi_static_acceleration.unwrap_or_default(),
        ),
        quasi_static_wrench: Vec6::from(t.quasi_static_wrench.unwrap_or_default()),
        min_mode_separation_hz: pos("min_mode_separation_hz", t.min_mode_separation_hz)?,
    };
    for (name, v) in [
        ("max_leg_force_n", r.max_leg_force_n),
        ("max_leg_deflection_m", r.max_leg_deflection_m),
    ] {
        if v.is_some() && !r.has_load() {
            return Err(ModelError::new(
                format!("requirements.{name}"),
                Problem::Missing(
                    "a load case: requirements.quasi_static_acceleration or requirements.quasi_static_wrench".into(),
                ),
            ));
        }
    }
    if r.min_mode_separation_hz.is_some() && appendages.is_empty() {
        return Err(ModelError::new(
            "requirements.min_mode_separation_hz",
            Problem::NotAllowed(
                "separates hexapod and appendage modes: needs [[appendages]] on a free base".into(),
            ),
        ));
    }
    Ok(r)
}

/// The `[tolerances]` table: every value not negative (finite already), absent ones zero.
fn validate_tolerances(t: &TolerancesTable) -> Result<Tolerances, ModelError> {
    let check = |keys: &[&str], values: &[Option<f64>]| {
        keys.iter()
            .zip(values)
            .map(|(key, v)| {
                let v = v.unwrap_or(0.0);
                if v < 0.0 {
                    Err(ModelError::new(
                        format!("tolerances.{key}"),
                        Problem::Negative(v),
                    ))
                } else {
                    Ok(v)
                }
            })
            .collect::<Result<Vec<f64>, ModelError>>()
    };
    let values = check(
        &TOLERANCE_KEYS,
        &[
            t.leg_stiffness_rel,
            t.attachment_point_m,
            t.leg_length_m,
            t.mass_rel,
            t.inertia_rel,
            t.center_of_mass_m,
        ],
    )?;
    let leg_terms = check(
        &LEG_TERM_TOLERANCE_KEYS,
        &[
            t.bending_stiffness_rel,
            t.joint_stiffness_rel,
            t.strut_mass_rel,
            t.preload_n,
        ],
    )?;
    Ok(Tolerances::from_values(
        std::array::from_fn(|i| values[i]),
        t.distribution.unwrap_or_default(),
    )
    .with_leg_terms(std::array::from_fn(|i| leg_terms[i])))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_tolerances_are_zero_and_negative_ones_are_rejected() {
        let t = validate_tolerances(&TolerancesTable::default()).unwrap();
        assert!(t.is_zero());
        assert_eq!(t.distribution, crate::model::Distribution::Normal);
        let bad = TolerancesTable {
            preload_n: Some(-0.1),
            ..Default::default()
        };
        let e = validate_tolerances(&bad).unwrap_err();
        assert_eq!(e.key, "tolerances.preload_n");
    }
}
