//! Design sensitivities: the derivative of each natural frequency with respect to each numeric
//! model key, analytically.
//!
//! # Method
//!
//! For `K φ = λ M φ` with mass-normalised `φ` (`φᵀ M φ = 1`) and a simple eigenvalue
//! (Fox and Kapoor, *AIAA J.* 6, 1968; Nelson, *AIAA J.* 14, 1976):
//!
//! ```text
//! dλ/dp = φᵀ (dK/dp - λ dM/dp) φ,     df/dp = (dλ/dp) / (8 π² f),     f = sqrt(λ) / 2π
//! ```
//!
//! For an eigenvalue repeated `g` times (the paper's 120 Hz and 400 Hz pairs), any basis `Φ_g`
//! of its eigenspace is as good as another, and the formula above depends on the basis. The
//! derivatives of the `g` eigenvalue branches are the eigenvalues of the `g x g` matrix
//! `Φ_gᵀ (dK/dp - λ dM/dp) Φ_g` (Lancaster 1964; Seyranian, Lund and Olhoff, *Struct. Optim.*
//! 8, 1994). They are reported ascending: the lower mode of the pair gets the smaller one,
//! which is the derivative of the sorted frequencies for an increasing parameter.
//!
//! The normalised sensitivity is `(p / f) df/dp = p (dλ/dp) / (2 λ)`: the relative change of the
//! frequency per relative change of the parameter.
//!
//! # Derivatives of K and M
//!
//! With `K = Σᵢ kᵢ Jᵢ Jᵢᵀ` (`Jᵢ = [uᵢ; rᵢ × uᵢ]`, `Lᵢ = pᵢ - bᵢ`, `uᵢ = Lᵢ / lᵢ`, `rᵢ = pᵢ - o`) and
//! `M = T(c - o)ᵀ diag(m I, I_c) T(c - o)`, for changes `dpᵢ`, `dbᵢ` of the attachment points and
//! `do` of the reference point:
//!
//! ```text
//! duᵢ = (I - uᵢuᵢᵀ)(dpᵢ - dbᵢ) / lᵢ,   d(rᵢ × uᵢ) = (dpᵢ - do) × uᵢ + rᵢ × duᵢ
//! dK = Σᵢ dkᵢ Jᵢ Jᵢᵀ + kᵢ (dJᵢ Jᵢᵀ + Jᵢ dJᵢᵀ),   dkᵢ = -kᵢ uᵢ·(dpᵢ - dbᵢ) / lᵢ  (beam legs, k = EA/l)
//! dM = dTᵀ M_c T + Tᵀ dM_c T + Tᵀ M_c dT,   dT = [[0, -[dc - do]×], [0, 0]]
//! ```
//!
//! The 6-3 parameters move the points through Eqs. 1-6: platform point `r_P (cos η, sin η, 0)`,
//! base point `(r_B cos θ, r_B sin θ, -h)`, `θ = η ∓ β/2`, `h² = l² - r_B² - r_P² + 2 r_B r_P
//! cos(β/2)`. A leg-property key (`legs.stiffness`, `legs.youngs_modulus`,
//! `legs.cross_section` or a `legs.per_leg[i]` one) scales the stiffness of the legs that take
//! their value from it: `dkᵢ/dp = kᵢ / p`.
//!
//! # The whole model
//!
//! The closed forms above are the paper's axial, unloaded legs with massless struts. For any
//! other model (leg bending, flexure joints, a leg matrix or modal summary, preload, gravity,
//! strut masses) the eigenvalue derivatives are the same formula, with `dK/dp` and `dM/dp` the
//! central differences of the whole assembled model's matrices ([`crate::assembled`]) at
//! `p ± h`, each model re-validated from its file (`h` as in [`step_for`]): a semi-analytic
//! sensitivity, exact for every term of `K` and `M` that is at most quadratic in `p` and
//! accurate to `O(h²)` (about 1e-8 relative) otherwise. Keys that change neither matrix (dampers,
//! stroke and angle limits, requirements) are not listed.
//!
//! With a free base the matrices are the whole model's ([`LinearSystem::of_model`]: platform,
//! base and appendages, `n x n`) and the frequencies its flexible ones, the rigid-body modes
//! (eigenvalue zero at every value of a key) left out; the base's and the appendages' keys are
//! parameters too.
//!
//! # Keys
//!
//! Every numeric key of the file ([`crate::input::keys`]) except those that change neither `K`
//! nor `M` (`damping`, `preload` of an unloaded axial model; `base.*` and the appendages' keys
//! on a fixed base). `platform.inertia[i][j]` (and `base.inertia[i][j]`), `i < j`, moves both symmetric entries; `[j][i]`
//! is not listed again. The reference point's keys have zero sensitivity (the frequencies do
//! not depend on where `K` and `M` are expressed), which the tests check.
//!
//! [`finite_differences`] gives the same derivatives by central differences of the re-solved
//! model (the branches of a repeated eigenvalue matched across the step), as a check.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::geometry::LEG_COUNT;
use crate::input::file::ModelFile;
use crate::input::keys::{self, KeyError};
use crate::input::{ModelError, Resolver};
use crate::leg::{AxialStiffness, jacobian_row};
use crate::math::{Mat3, Mat6, Vec3, Vec6, to_dynamic, transport};
use crate::model::{Base, Model};
use crate::modes::{Modes, ModesError, repeated};
use crate::system::LinearSystem;

/// Relative step of the central differences: small enough for a truncation error of order
/// 1e-8, large enough for a round-off error of order 1e-11.
pub const FINITE_DIFFERENCE_STEP: f64 = 1e-4;

/// Why sensitivities cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// The model file is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A key is unknown or its change makes the model invalid.
    #[error(transparent)]
    Key(#[from] KeyError),
    /// The eigenproblem has no solution.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// The key is not a parameter of the frequencies.
    #[error("`{0}` is not a parameter of the fixed-base frequencies")]
    NotAParameter(String),
}

/// The sensitivities of the six frequencies to one key.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sensitivity {
    /// The model key.
    pub key: String,
    /// Its value in the model.
    pub value: f64,
    /// `dλ_j/dp` ((rad/s)² per unit of the key), modes ascending.
    pub eigenvalue_derivatives: Vec<f64>,
    /// `df_j/dp` (Hz per unit of the key).
    pub frequency_derivatives_hz: Vec<f64>,
    /// `(p / f_j) df_j/dp` (dimensionless).
    pub normalised: Vec<f64>,
}

/// Every key's sensitivities.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sensitivities {
    /// The model's frequencies (Hz), ascending: with a free base the whole model's flexible
    /// ones (its rigid-body modes left out).
    pub frequencies_hz: Vec<f64>,
    /// One entry per key, in the file's order.
    pub parameters: Vec<Sensitivity>,
}

/// How a key enters `K` and `M`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// A 6-3 parameter: 0 `r_P`, 1 `r_B`, 2 `β` (deg), 3 `l`.
    SixThree(usize),
    /// A coordinate of an attachment point: (base?, leg, axis).
    Point(bool, usize, usize),
    /// Scales the stiffness of the legs marked.
    LegScale([bool; LEG_COUNT]),
    /// The platform mass.
    Mass,
    /// `I_c[i][j]` and `[j][i]`.
    Inertia(usize, usize),
    /// A coordinate of the centre of mass.
    CenterOfMass(usize),
    /// A coordinate of the reference point.
    Reference(usize),
}

/// Splits `a.b[1][2].c` into names and indices.
fn parse(key: &str) -> (Vec<&str>, Vec<usize>) {
    let mut names = Vec::new();
    let mut idx = Vec::new();
    for part in key.split('.') {
        let (name, rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        names.push(name);
        for i in rest.split('[').filter(|s| !s.is_empty()) {
            idx.push(i.trim_end_matches(']').parse().unwrap_or(usize::MAX));
        }
    }
    (names, idx)
}

/// How `key` enters the model, or `None` if it does not change the fixed-base frequencies.
fn kind_of(file: &ModelFile, model: &Model, key: &str) -> Option<Kind> {
    let (names, idx) = parse(key);
    let uses = |leg: usize, name: &str| {
        matches!(
            (model.legs[leg].axial, name),
            (AxialStiffness::Direct { .. }, "stiffness")
                | (
                    AxialStiffness::Beam { .. },
                    "youngs_modulus" | "cross_section"
                )
        )
    };
    let own = |leg: usize, name: &str| {
        file.legs
            .per_leg
            .as_ref()
            .and_then(|p| p.get(leg))
            .is_some_and(|e| match name {
                "stiffness" => e.stiffness.is_some(),
                "youngs_modulus" => e.youngs_modulus.is_some(),
                "cross_section" => e.cross_section.is_some(),
                _ => false,
            })
    };
    match (names.as_slice(), idx.as_slice()) {
        (["geometry", name], []) => [
            "platform_radius",
            "base_radius",
            "base_angle_deg",
            "leg_length",
        ]
        .iter()
        .position(|n| n == name)
        .map(Kind::SixThree),
        (["geometry", "base_points"], [i, a]) => Some(Kind::Point(true, *i, *a)),
        (["geometry", "platform_points"], [i, a]) => Some(Kind::Point(false, *i, *a)),
        (["legs", name], []) if ["stiffness", "youngs_modulus", "cross_section"].contains(name) => {
            Some(Kind::LegScale(std::array::from_fn(|i| {
                uses(i, name) && !own(i, name)
            })))
        }
        (["legs", "per_leg", name], [i])
            if *i < LEG_COUNT
                && ["stiffness", "youngs_modulus", "cross_section"].contains(name) =>
        {
            Some(Kind::LegScale(std::array::from_fn(|l| {
                l == *i && uses(l, name)
            })))
        }
        (["platform", "mass"], []) => Some(Kind::Mass),
        (["platform", "inertia"], [i, j]) if i <= j && *j < 3 => Some(Kind::Inertia(*i, *j)),
        (["platform", "center_of_mass"], [k]) if *k < 3 => Some(Kind::CenterOfMass(*k)),
        (["reference", "point"], [k]) if *k < 3 => Some(Kind::Reference(*k)),
        _ => None,
    }
}

/// The derivatives of the platform and base points with respect to a 6-3 parameter.
fn six_three_point_derivatives(model: &Model, which: usize) -> ([Vec3; 6], [Vec3; 6]) {
    let Some((p, d)) = model.geometry.six_three() else {
        return ([Vec3::zeros(); 6], [Vec3::zeros(); 6]);
    };
    let (rp, rb, beta, l, h) = (
        p.platform_radius_m,
        p.base_radius_m,
        p.base_angle_rad,
        p.leg_length_m,
        d.height_m,
    );
    let (s, c) = (beta / 2.0).sin_cos();
    // dh for r_P, r_B, β (rad), l.
    let dh = [
        -(rp - rb * c) / h,
        -(rb - rp * c) / h,
        -(rb * rp * s) / (2.0 * h),
        l / h,
    ];
    let mut dp = [Vec3::zeros(); 6];
    let mut db = [Vec3::zeros(); 6];
    for i in 0..LEG_COUNT {
        let eta = crate::geometry::SIX_THREE_PLATFORM_AZIMUTHS_DEG[i].to_radians();
        let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
        let theta = eta + sign * beta / 2.0;
        if which == 0 {
            dp[i] = Vec3::new(eta.cos(), eta.sin(), 0.0);
        }
        db[i] = match which {
            1 => Vec3::new(theta.cos(), theta.sin(), 0.0),
            2 => Vec3::new(-theta.sin(), theta.cos(), 0.0) * (rb * sign / 2.0),
            _ => Vec3::zeros(),
        };
        db[i].z = -dh[which];
    }
    if which == 2 {
        // The key is in degrees.
        let per_deg = std::f64::consts::PI / 180.0;
        dp = dp.map(|v| v * per_deg);
        db = db.map(|v| v * per_deg);
    }
    (dp, db)
}

/// `dK` for point changes `dp`, `db`, reference change `dref`, stiffness scale `scale`.
fn d_stiffness(
    model: &Model,
    dp: &[Vec3; 6],
    db: &[Vec3; 6],
    dref: &Vec3,
    scale: &[f64; 6],
) -> Mat6 {
    let k = model.axial_stiffnesses_n_per_m();
    let o = model.reference_m;
    let mut dk_total = Mat6::zeros();
    for (i, leg) in model.geometry.legs().iter().enumerate() {
        let u = leg.unit;
        let l = leg.length_m;
        let dl_vec = dp[i] - db[i];
        let du = (dl_vec - u * u.dot(&dl_vec)) / l;
        let r = leg.platform_point_m - o;
        let dm = (dp[i] - dref).cross(&u) + r.cross(&du);
        let j = jacobian_row(leg, &o);
        let dj = Vec6::new(du.x, du.y, du.z, dm.x, dm.y, dm.z);
        let beam = matches!(model.legs[i].axial, AxialStiffness::Beam { .. });
        let dk = if beam {
            -k[i] * u.dot(&dl_vec) / l
        } else {
            0.0
        } + scale[i];
        dk_total += dk * j * j.transpose() + k[i] * (dj * j.transpose() + j * dj.transpose());
    }
    dk_total
}

/// `dM` for a change `dmc` of the mass matrix at the centre of mass and `dr` of `c - o`.
fn d_mass(model: &Model, dmc: &Mat6, dr: &Vec3) -> Mat6 {
    let body = &model.platform;
    let t = transport(&(body.center_of_mass_m - model.reference_m));
    let mc = body.mass_matrix_at_center_of_mass();
    let mut dt = Mat6::zeros();
    dt.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-crate::math::skew(dr)));
    dt.transpose() * mc * t + t.transpose() * dmc * t + t.transpose() * mc * dt
}

/// `(dK, dM)` for one key.
fn derivatives(model: &Model, kind: Kind, value: f64) -> (Mat6, Mat6) {
    let zero3 = [Vec3::zeros(); 6];
    let none = [0.0; 6];
    let no_dm = Mat6::zeros();
    match kind {
        Kind::SixThree(which) => {
            let (dp, db) = six_three_point_derivatives(model, which);
            (d_stiffness(model, &dp, &db, &Vec3::zeros(), &none), no_dm)
        }
        Kind::Point(base, leg, axis) => {
            let mut d = zero3;
            d[leg][axis] = 1.0;
            let (dp, db) = if base { (zero3, d) } else { (d, zero3) };
            (d_stiffness(model, &dp, &db, &Vec3::zeros(), &none), no_dm)
        }
        Kind::LegScale(legs) => {
            let k = model.axial_stiffnesses_n_per_m();
            let scale = std::array::from_fn(|i| if legs[i] { k[i] / value } else { 0.0 });
            (
                d_stiffness(model, &zero3, &zero3, &Vec3::zeros(), &scale),
                no_dm,
            )
        }
        Kind::Mass => {
            let mut dmc = Mat6::zeros();
            dmc.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Mat3::identity());
            (Mat6::zeros(), d_mass(model, &dmc, &Vec3::zeros()))
        }
        Kind::Inertia(i, j) => {
            let mut dmc = Mat6::zeros();
            dmc[(3 + i, 3 + j)] = 1.0;
            dmc[(3 + j, 3 + i)] = 1.0;
            (Mat6::zeros(), d_mass(model, &dmc, &Vec3::zeros()))
        }
        Kind::CenterOfMass(a) => {
            let mut dr = Vec3::zeros();
            dr[a] = 1.0;
            (Mat6::zeros(), d_mass(model, &Mat6::zeros(), &dr))
        }
        Kind::Reference(a) => {
            let mut dref = Vec3::zeros();
            dref[a] = 1.0;
            (
                d_stiffness(model, &zero3, &zero3, &dref, &none),
                d_mass(model, &Mat6::zeros(), &(-dref)),
            )
        }
    }
}

/// The groups `[start, end)` of repeated eigenvalues ([`crate::modes::repeated`]).
fn groups(eigenvalues: &[f64]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < eigenvalues.len() {
        let mut end = start + 1;
        while end < eigenvalues.len()
            && repeated(eigenvalues[start].sqrt(), eigenvalues[end].sqrt())
        {
            end += 1;
        }
        out.push((start, end));
        start = end;
    }
    out
}

/// The model's `K` and `M`: the platform's 6x6 on a fixed base, the whole model's
/// ([`LinearSystem::of_model`]: platform, base, appendages) on a free one.
fn matrices(model: &Model) -> (DMatrix<f64>, DMatrix<f64>) {
    if let Base::Free(_) = model.base {
        let system = LinearSystem::of_model(model);
        return (system.stiffness().clone(), system.mass().clone());
    }
    let a = model.assembled();
    (to_dynamic(&a.stiffness), to_dynamic(&a.mass))
}

/// The flexible modes of the model: eigenvalues ascending and their mass-normalised shapes
/// (a free base's rigid-body modes, whose eigenvalue is zero, left out).
fn flexible_modes(model: &Model) -> Result<(Vec<f64>, DMatrix<f64>), SensitivityError> {
    let (k, m) = matrices(model);
    let modes = Modes::try_new(&k, &m)?.flexible();
    Ok((
        modes.eigenvalues().iter().copied().collect(),
        modes.shapes().clone(),
    ))
}

/// The model of a file, its referred files read by `resolve`.
fn model_of(file: &ModelFile, resolve: &Resolver<'_>) -> Result<Model, SensitivityError> {
    Ok(Model::try_from_file_with(file, resolve)?.0)
}

/// Sections and keys that change neither `K` nor `M` (the base and the appendages do only with
/// a free base; gravity only on a fixed one, a free base being in free fall).
fn outside_k_and_m(key: &str, free_base: bool) -> bool {
    let section = key.split(['.', '[']).next();
    let within = |names: &[&str]| names.iter().any(|s| section == Some(*s));
    within(&["requirements", "damping", "tolerances"])
        || (!free_base && within(&["appendages", "base"]))
        || (free_base && within(&["environment"]))
        || ["damping", "loss_factor", "stroke", "joint_angle_deg"]
            .iter()
            .any(|s| key.split('[').next().is_some_and(|k| k.ends_with(s)))
        || key.contains(".stroke[")
}

/// `(dK, dM)` of the whole model by central differences of its matrices (module doc).
fn matrix_derivatives(
    file: &ModelFile,
    key: &str,
    resolve: &Resolver<'_>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SensitivityError> {
    let value = keys::get(file, key)?;
    let h = step_for_with(file, key, resolve)?;
    let at = |p: f64| -> Result<(DMatrix<f64>, DMatrix<f64>), SensitivityError> {
        Ok(matrices(&model_of(&keys::set(file, key, p)?, resolve)?))
    };
    let (kp, mp) = at(value + h)?;
    let (km, mm) = at(value - h)?;
    Ok(((kp - km) / (2.0 * h), (mp - mm) / (2.0 * h)))
}

impl Sensitivities {
    /// The sensitivities of a model file's fixed-base frequencies to each of its keys (a model
    /// that refers to no file).
    pub fn try_new(file: &ModelFile) -> Result<Self, SensitivityError> {
        Self::try_new_with(file, &crate::input::no_files)
    }

    /// The sensitivities of a model file's fixed-base frequencies to each of its keys, the
    /// files it refers to read by `resolve` (paths as written in the file).
    pub fn try_new_with(
        file: &ModelFile,
        resolve: &Resolver<'_>,
    ) -> Result<Self, SensitivityError> {
        let model = model_of(file, resolve)?;
        let closed_form = model.is_axial_only();
        let free_base = matches!(model.base, Base::Free(_));
        let (lambda, phi) = flexible_modes(&model)?;
        let frequencies_hz: Vec<f64> = lambda
            .iter()
            .map(|l| l.sqrt() / std::f64::consts::TAU)
            .collect();
        let groups = groups(&lambda);
        let mut parameters = Vec::new();
        for key in keys::numeric_keys(file) {
            if keys::is_inertia_mirror(&key) {
                continue;
            }
            let value = keys::get(file, &key)?;
            let (dk, dm) = if closed_form {
                let Some(kind) = kind_of(file, &model, &key) else {
                    continue;
                };
                let (dk, dm) = derivatives(&model, kind, value);
                (to_dynamic(&dk), to_dynamic(&dm))
            } else {
                if outside_k_and_m(&key, free_base) {
                    continue;
                }
                let (dk, dm) = matrix_derivatives(file, &key, resolve)?;
                let still = |m: &DMatrix<f64>| m.iter().all(|&v| v == 0.0);
                if still(&dk) && still(&dm) && !key.starts_with("reference.") {
                    continue;
                }
                (dk, dm)
            };
            let mut dl = vec![0.0; lambda.len()];
            for &(start, end) in &groups {
                let g = end - start;
                let basis = phi.columns(start, g);
                let mean = lambda[start..end].iter().sum::<f64>() / g as f64;
                let projected: DMatrix<f64> = basis.transpose() * (&dk - &dm * mean) * basis;
                let projected = (&projected + projected.transpose()) * 0.5;
                let mut values: Vec<f64> = if g == 1 {
                    vec![projected[(0, 0)]]
                } else {
                    SymmetricEigen::new(projected)
                        .eigenvalues
                        .iter()
                        .copied()
                        .collect()
                };
                values.sort_by(f64::total_cmp);
                dl[start..end].copy_from_slice(&values);
            }
            let frequency_derivatives_hz = (0..dl.len())
                .map(|j| dl[j] / (8.0 * std::f64::consts::PI.powi(2) * frequencies_hz[j]))
                .collect();
            let normalised = (0..dl.len())
                .map(|j| value * dl[j] / (2.0 * lambda[j]))
                .collect();
            parameters.push(Sensitivity {
                key,
                value,
                eigenvalue_derivatives: dl,
                frequency_derivatives_hz,
                normalised,
            });
        }
        Ok(Self {
            frequencies_hz,
            parameters,
        })
    }
}

/// The step of [`finite_differences`] for `key`: [`FINITE_DIFFERENCE_STEP`] times its value,
/// or, for a key whose value is zero, times the model's length scale (positions) or the mean
/// principal moment (inertia entries).
pub fn step_for(file: &ModelFile, key: &str) -> Result<f64, SensitivityError> {
    step_for_with(file, key, &crate::input::no_files)
}

/// [`step_for`] for a model that refers to files, read by `resolve`.
pub fn step_for_with(
    file: &ModelFile,
    key: &str,
    resolve: &Resolver<'_>,
) -> Result<f64, SensitivityError> {
    let value = keys::get(file, key)?;
    if value != 0.0 {
        return Ok(FINITE_DIFFERENCE_STEP * value.abs());
    }
    let model = model_of(file, resolve)?;
    let scale = if key.starts_with("platform.inertia") {
        model.platform.inertia_kg_m2.trace() / 3.0
    } else if let (true, Base::Free(base)) = (key.starts_with("base.inertia"), &model.base) {
        base.inertia_kg_m2.trace() / 3.0
    } else if key.starts_with("geometry")
        || key.starts_with("platform.center_of_mass")
        || key.starts_with("base.center_of_mass")
        || key.starts_with("reference")
    {
        model.geometry.length_scale_m(&model.reference_m)
    } else {
        1.0
    };
    Ok(FINITE_DIFFERENCE_STEP * scale)
}

/// `dλ_j/dp` for `key` by finite differences of the re-solved model.
///
/// A simple eigenvalue's derivative is the central difference with step `h`. For a group of
/// repeated eigenvalues the sorted eigenvalues are not differentiable (the branches cross or
/// touch), so the group's mean derivative (the derivative of its trace, smooth) is the central
/// difference of the group's sum, and each branch's deviation from it comes from forward
/// differences: at `p + h'`, `h' > 0` small, the sorted eigenvalues of the group are
/// `λ + h' μ_k + h'² κ_k + O(h'³)` with `μ_k` the branch derivatives ascending, so the
/// Richardson combination `(4 (λ(h') - λ) - (λ(2h') - λ)) / 2h'` gives `μ_k` to `O(h'²)`
/// (`h' = h / 100`).
pub fn finite_differences(
    file: &ModelFile,
    key: &str,
    h: f64,
) -> Result<Vec<f64>, SensitivityError> {
    finite_differences_with(file, key, h, &crate::input::no_files)
}

/// [`finite_differences`] for a model that refers to files, read by `resolve`.
pub fn finite_differences_with(
    file: &ModelFile,
    key: &str,
    h: f64,
    resolve: &Resolver<'_>,
) -> Result<Vec<f64>, SensitivityError> {
    let model = model_of(file, resolve)?;
    if model.is_axial_only() && kind_of(file, &model, key).is_none() {
        return Err(SensitivityError::NotAParameter(key.to_string()));
    }
    let value = keys::get(file, key)?;
    let nominal = flexible_modes(&model)?.0;
    let at = |p: f64| -> Result<Vec<f64>, SensitivityError> {
        let m = model_of(&keys::set(file, key, p)?, resolve)?;
        Ok(flexible_modes(&m)?.0)
    };
    let (plus, minus) = (at(value + h)?, at(value - h)?);
    let small = h * 1e-2;
    let (once, twice) = (at(value + small)?, at(value + 2.0 * small)?);
    let mut out = vec![0.0; nominal.len()];
    for (start, end) in groups(&nominal) {
        let g = end - start;
        let sum = |v: &[f64]| v[start..end].iter().sum::<f64>();
        let mean = (sum(&plus) - sum(&minus)) / (2.0 * h * g as f64);
        let slopes: Vec<f64> = (start..end)
            .map(|k| (4.0 * (once[k] - nominal[k]) - (twice[k] - nominal[k])) / (2.0 * small))
            .collect();
        let slope_mean = slopes.iter().sum::<f64>() / g as f64;
        for (k, slope) in slopes.iter().enumerate() {
            out[start + k] = if g == 1 {
                mean
            } else {
                mean + slope - slope_mean
            };
        }
    }
    Ok(out)
}

/// How far analytic derivatives `analytic` are from finite differences `fd` of step `h`,
/// relative: `max_j |a_j - fd_j| / max(|fd_j|, 1e6 φ_j)`. The floor `φ_j = 1e-9 max|fd| + 1e-7
/// λ_j / s + 100 ε λ_max / h` (`s = h / FINITE_DIFFERENCE_STEP` the key's scale) is the noise of
/// the differences of a derivative that vanishes (round-off, or a pair split only to second
/// order), so a result at most 1e-6 means agreement to 1e-6 relative, or within that noise.
pub fn relative_deviation(frequencies_hz: &[f64], analytic: &[f64], fd: &[f64], h: f64) -> f64 {
    let lambda: Vec<f64> = frequencies_hz
        .iter()
        .map(|f| (f * std::f64::consts::TAU).powi(2))
        .collect();
    let largest = fd.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let highest = lambda.last().copied().unwrap_or(0.0);
    let scale = h / FINITE_DIFFERENCE_STEP;
    (0..lambda.len().min(analytic.len()).min(fd.len()))
        .map(|j| {
            let floor =
                1e-9 * largest + 1e-7 * lambda[j] / scale + 100.0 * f64::EPSILON * highest / h;
            (analytic[j] - fd[j]).abs() / fd[j].abs().max(1e6 * floor)
        })
        .fold(0.0, f64::max)
}
