//! The hexapod as Nastran bulk data: two GRIDs joined by the 12x12 two-port stiffness
//! ([`crate::two_port`]), the platform as a `CONM2`, ready to be `INCLUDE`d in a structural model.
//!
//! # Cards
//!
//! With `n` the ID offset (`--id-offset`, default 0):
//!
//! * `CORD2R n+1`: the hexapod frame `{P}` (at equilibrium), defined in the basic system with
//!   the identity placement. Placing the hexapod in a larger model means editing this one card
//!   (its `RID`, `A`, `B`, `C`): every other card refers to it.
//! * `GRID n+1`: the platform reference point `o`; `GRID n+2`: the base reference point `o_B`.
//!   Both are located in, and have their displacements in (`CP = CD = n+1`), the frame `{P}`,
//!   so the DOF order of each GRID (components 1-6) is the model's `[x, y, z, rx, ry, rz]`.
//! * the stiffness, one of (`--stiffness`):
//!   * `dmig` (default): `DMIG` matrix `KHEX` (`KHX<n>` when `n > 0`), symmetric (`IFO = 6`,
//!     lower triangle) or square (`IFO = 1`) when the model's `K` is not symmetric (the load
//!     stiffness of a weight), real double precision (`TIN = 2`). It is added to the
//!     structure's stiffness by the case control `K2GG = KHEX`: direct matrix input works in
//!     every solution sequence (statics, modes, frequency and transient response), takes a
//!     non-symmetric matrix, and has damping (`B2GG`) and mass (`M2GG`) siblings, hence the
//!     default;
//!   * `genel`: a `GENEL` element (stiffness form, `UI` the platform GRID, `UD` the base GRID,
//!     `S = T(o - o_B)` the rigid-body transport): an element, so it needs no case control and
//!     shows in element lists, free-body and grid-point-force output, where a superelement or
//!     a model checker expects connections to be elements. Nastran builds from it
//!     `[[K, -K S], [-Sᵀ K, Sᵀ K S]]`, which is the two-port exactly (see [`crate::two_port`]).
//!     Symmetric `K` only;
//!   * `cbush`: a `CBUSH` with its `PBUSH`, diagonal in its own principal frame (a second
//!     `CORD2R n+2`) at an offset point `c`: written only when that element reproduces the
//!     two-port to round-off (`K` decouples at some point `c` and its translational and
//!     rotational blocks share principal axes, as a symmetric hexapod's do), refused with the
//!     reason otherwise ([`CbushError`]).
//! * `--damping`: the two-port damping of the legs' dampers and modal damping, `DMIG BHEX`
//!   (case control `B2GG = BHEX`), the same link form as the stiffness.
//! * `CONM2 n+1` on the platform GRID: mass, centre of mass offset from `o` and inertia about
//!   the centre of mass in `{P}` axes. Nastran's products of inertia are `I21 = ∫ x y dm` (the
//!   inertia matrix has `-I21` off the diagonal), so the fields are the negated off-diagonal
//!   terms of the tensor. A free base's body is `CONM2 n+2` on the base GRID.
//!
//! * struts with mass (`[legs.strut]`): `DMIG MHEX` (`MHX<n>`, case control `M2GG = MHEX`), the
//!   struts' exact small-motion mass matrix ([`crate::assembled::strut_mass_matrix_two_body`])
//!   on the 12 DOFs of the two GRIDs, symmetric: each strut's ends move with the platform and
//!   the base, so its mass couples the two GRIDs. On a clamped base GRID its platform block is
//!   what the model's `M` adds to the platform's `CONM2`.
//!
//! A free base's flexible appendages have no form here: a model with appendages is refused with
//! the feature named ([`NastranError`]).
//!
//! # Numbers
//!
//! SI units (N, m, kg, s; rad for rotations). Each real is the representation that fits the
//! field and reads back nearest to the `f64`: free field keeps all 17 significant digits,
//! large field (16 characters) 12 or more, small field (8 characters) 5 or more. Nastran's own
//! forms are used: a decimal point always, the exponent with or without `E` (`1.5-3`).
//!
//! The text is built here; writing it is the caller's (the command writes it atomically).

use std::fmt::Write;

use nalgebra::{DMatrix, Matrix3, SymmetricEigen};

use crate::assembled::strut_mass_matrix_two_body;
use crate::leg::StrutMass;
use crate::math::{Mat3, Mat6, Vec3, transport_matrix};
use crate::model::{Base, Model};
use crate::two_port::{TwoPortStiffness, at_ports, two_port_of};

/// How the stiffness is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StiffnessCard {
    /// `DMIG` for `K2GG`.
    Dmig,
    /// A `GENEL` element.
    Genel,
    /// An equivalent `CBUSH`, where one is exact.
    Cbush,
}

/// Nastran's field formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldFormat {
    /// Comma-separated fields, every real with 17 significant digits.
    Free,
    /// Fixed 8-character fields.
    Small,
    /// Fixed 16-character fields (`NAME*`).
    Large,
}

/// What to write.
#[derive(Debug, Clone, PartialEq)]
pub struct NastranOptions {
    /// Added to every card ID (coordinate systems, GRIDs, elements, properties).
    pub id_offset: u32,
    /// The field format.
    pub field: FieldFormat,
    /// How the stiffness is written.
    pub stiffness: StiffnessCard,
    /// Whether to add the two-port damping (`B2GG`).
    pub damping: bool,
    /// The base port's reference point `o_B` (m, `{P}`).
    pub base_reference_m: Vec3,
}

/// Where the model came from, for the header.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The tool and its version.
    pub tool: String,
    /// The model file (or `built-in`).
    pub source: String,
    /// The model file's SHA-256, hex.
    pub sha256: String,
}

/// Why no `CBUSH` reproduces the two-port.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CbushError {
    /// `Kt⁻¹ Kc` is not skew: no point removes the translation-rotation coupling.
    #[error(
        "no point decouples translation and rotation in K (the symmetric part of Kt⁻¹ Kc is {relative:.1e} of it), so no CBUSH is exact"
    )]
    Coupled {
        /// `‖sym(Kt⁻¹ Kc)‖ / ‖Kt⁻¹ Kc‖`.
        relative: f64,
    },
    /// The translational and the rotational blocks have no principal frame in common.
    #[error(
        "the translational and rotational stiffnesses have no principal axes in common (off-diagonal residue {relative:.1e}), so no CBUSH is exact"
    )]
    NoCommonAxes {
        /// The largest off-diagonal term in the best frame over the largest diagonal term.
        relative: f64,
    },
    /// The translational block is singular (a mechanism).
    #[error("the translational stiffness is singular, so no CBUSH is exact")]
    Singular,
}

/// Why the model cannot be written as bulk data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NastranError {
    /// `--stiffness cbush` on a model whose two-port no CBUSH reproduces.
    #[error("--stiffness cbush: {0}; use --stiffness dmig or genel")]
    Cbush(#[from] CbushError),
    /// `--stiffness genel` with a non-symmetric `K`.
    #[error(
        "--stiffness genel needs a symmetric K, and this model's is not (the load stiffness of its weight, gravity_m_per_s2); use --stiffness dmig"
    )]
    GenelNotSymmetric,
    /// `--damping` on a model without damping.
    #[error(
        "--damping: the model has no damping (no leg dampers, loss factors or modal damping ratios)"
    )]
    NoDamping,
    /// A model feature with no bulk-data form here.
    #[error("{feature} cannot be written as Nastran bulk data: {why}")]
    Unsupported {
        /// The model key.
        feature: &'static str,
        /// Why.
        why: &'static str,
    },
    /// The IDs or the DMIG names would not fit Nastran's eight characters.
    #[error(
        "--id-offset {offset} is too large: it must be below 100000 (the DMIG names KHX<offset> have at most eight characters)"
    )]
    IdOffset {
        /// The offset given.
        offset: u32,
    },
}

/// One field of a card.
#[derive(Debug, Clone, PartialEq)]
enum Field {
    Int(i64),
    Real(f64),
    Text(String),
    Blank,
}

use Field::{Blank, Int, Real};

fn text(s: &str) -> Field {
    Field::Text(s.to_string())
}

/// The largest ID offset: the DMIG names `KHX<n>` have at most eight characters (and the
/// card IDs, `n + 4` at most, stay far below Nastran's 10⁸).
pub const MAX_ID_OFFSET: u32 = 99_999;

/// The model's bulk data (see the module doc).
pub fn bulk_data(
    model: &Model,
    options: &NastranOptions,
    provenance: &Provenance,
) -> Result<String, NastranError> {
    if !model.appendages.is_empty() {
        return Err(NastranError::Unsupported {
            feature: "appendages ([[appendages]])",
            why: "flexible appendages are modal models with no GRIDs here; export their FE models from their source",
        });
    }
    let n = options.id_offset;
    if n > MAX_ID_OFFSET {
        return Err(NastranError::IdOffset { offset: n });
    }
    let id = |k: u32| i64::from(n + k);
    let o = model.reference_m;
    let ob = options.base_reference_m;
    let two_port = TwoPortStiffness::new(model, &ob);
    let k = model.stiffness().matrix;
    let symmetric = is_symmetric(&k);
    let damping = if options.damping {
        let c = model.damping_matrix();
        if c.iter().all(|&v| v == 0.0) {
            return Err(NastranError::NoDamping);
        }
        Some(two_port_of(&c, &o, &ob))
    } else {
        None
    };
    let suffix = if n == 0 {
        "HEX".to_string()
    } else {
        format!("HX{n}")
    };
    let (k_name, b_name, m_name) = (
        format!("K{suffix}"),
        format!("B{suffix}"),
        format!("M{suffix}"),
    );
    let struts = model
        .legs
        .iter()
        .any(|l| !matches!(l.strut, StrutMass::Massless))
        .then(|| {
            let at_o = strut_mass_matrix_two_body(&model.geometry, &model.legs, &o);
            let m = at_ports(&at_o, &o, &ob);
            (&m + m.transpose()) * 0.5
        });

    let mut cards: Vec<(String, Vec<Field>)> = Vec::new();
    let mut body = String::new();
    let cord = id(1);
    cards.push((
        "CORD2R".into(),
        vec![
            Int(cord),
            Int(0),
            Real(0.0),
            Real(0.0),
            Real(0.0),
            Real(0.0),
            Real(0.0),
            Real(1.0),
            Real(1.0),
            Real(0.0),
            Real(0.0),
        ],
    ));
    for (g, p) in [(id(1), o), (id(2), ob)] {
        cards.push((
            "GRID".into(),
            vec![
                Int(g),
                Int(cord),
                Real(p.x),
                Real(p.y),
                Real(p.z),
                Int(cord),
            ],
        ));
    }
    let (gp, gb) = (id(1), id(2));
    let conm2 = |eid: i64, grid: i64, body: &crate::inertia::RigidBody, at: &Vec3| {
        let c = body.center_of_mass_m - at;
        let i = body.inertia_kg_m2;
        (
            "CONM2".to_string(),
            vec![
                Int(eid),
                Int(grid),
                Int(cord),
                Real(body.mass_kg),
                Real(c.x),
                Real(c.y),
                Real(c.z),
                Blank,
                Real(i[(0, 0)]),
                Real(-i[(1, 0)]),
                Real(i[(1, 1)]),
                Real(-i[(2, 0)]),
                Real(-i[(2, 1)]),
                Real(i[(2, 2)]),
            ],
        )
    };
    cards.push(conm2(id(1), gp, &model.platform, &o));
    if let Base::Free(base) = &model.base {
        cards.push(conm2(id(2), gb, base, &ob));
    }
    match options.stiffness {
        StiffnessCard::Dmig => {
            cards.extend(dmig(&k_name, &two_port.matrix, symmetric, gp, gb));
        }
        StiffnessCard::Genel => {
            if !symmetric {
                return Err(NastranError::GenelNotSymmetric);
            }
            cards.push(genel(id(3), &k, &o, &ob, gp, gb));
        }
        StiffnessCard::Cbush => {
            let bush = cbush(&k, &o)?;
            cards.extend(cbush_cards(&bush, id(4), id(2), cord, gp, gb, &o));
        }
    }
    if let Some(b) = &damping {
        cards.extend(dmig(&b_name, b, is_symmetric_dyn(b), gp, gb));
    }
    if let Some(m) = &struts {
        cards.extend(dmig(&m_name, m, true, gp, gb));
    }

    let _ = writeln!(body, "$ Nastran bulk data written by {}", provenance.tool);
    let _ = writeln!(body, "$ model: {} ({})", model.name, provenance.source);
    let _ = writeln!(body, "$ model SHA-256: {}", provenance.sha256);
    let _ = writeln!(body, "$ units: SI (N, m, kg, s; rotations in rad)");
    let _ = writeln!(
        body,
        "$ frame: CORD2R {cord} is the hexapod frame {{P}} at equilibrium; edit it to place the hexapod"
    );
    let _ = writeln!(
        body,
        "$ GRID {gp}: platform reference point o = [{}, {}, {}] m",
        o.x, o.y, o.z
    );
    let _ = writeln!(
        body,
        "$ GRID {gb}: base reference point o_B = [{}, {}, {}] m",
        ob.x, ob.y, ob.z
    );
    let _ = writeln!(
        body,
        "$ DOFs: components 1-6 of each GRID = [x, y, z, rx, ry, rz] in CORD2R {cord} axes (small rotations)"
    );
    match options.stiffness {
        StiffnessCard::Dmig => {
            let _ = writeln!(
                body,
                "$ stiffness: DMIG {k_name}; select it in the case control with K2GG = {k_name}"
            );
        }
        StiffnessCard::Genel => {
            let _ = writeln!(
                body,
                "$ stiffness: GENEL {} (no case control needed)",
                id(3)
            );
        }
        StiffnessCard::Cbush => {
            let _ = writeln!(
                body,
                "$ stiffness: CBUSH {} / PBUSH {} in its principal frame CORD2R {} (exact for this model)",
                id(4),
                id(4),
                id(2)
            );
        }
    }
    if damping.is_some() {
        let _ = writeln!(
            body,
            "$ damping: DMIG {b_name} (viscous); select it with B2GG = {b_name}"
        );
    }
    let _ = writeln!(
        body,
        "$ mass: CONM2 {} (platform){}; {}",
        id(1),
        if matches!(model.base, Base::Free(_)) {
            format!(", CONM2 {} (base body)", id(2))
        } else {
            String::new()
        },
        if struts.is_some() {
            format!(
                "struts: DMIG {m_name} (their small-motion mass on both GRIDs); select it with M2GG = {m_name}"
            )
        } else {
            "struts massless".to_string()
        }
    );
    for (name, fields) in &cards {
        body.push_str(&card(name, fields, options.field));
    }
    Ok(body)
}

/// Whether `K` is symmetric to round-off (its antisymmetric part below 1e-13 of its largest
/// term).
fn is_symmetric(k: &Mat6) -> bool {
    (k - k.transpose()).amax() <= 1e-13 * k.amax()
}

fn is_symmetric_dyn(k: &DMatrix<f64>) -> bool {
    (k - k.transpose()).amax() <= 1e-13 * k.amax()
}

/// The 12 DOFs of the two GRIDs, as (grid, component).
fn dofs(gp: i64, gb: i64) -> Vec<(i64, i64)> {
    (1..=6)
        .map(|c| (gp, c))
        .chain((1..=6).map(|c| (gb, c)))
        .collect()
}

/// A DMIG matrix: the header, then one card per column (the lower triangle when symmetric,
/// from the symmetrised matrix; every non-zero term otherwise).
fn dmig(
    name: &str,
    m: &DMatrix<f64>,
    symmetric: bool,
    gp: i64,
    gb: i64,
) -> Vec<(String, Vec<Field>)> {
    let ifo = if symmetric { 6 } else { 1 };
    let mut out = vec![(
        "DMIG".to_string(),
        vec![
            text(name),
            Int(0),
            Int(ifo),
            Int(2),
            Int(0),
            Blank,
            Blank,
            Blank,
        ],
    )];
    let d = dofs(gp, gb);
    for (j, &(gj, cj)) in d.iter().enumerate() {
        let mut fields = vec![text(name), Int(gj), Int(cj), Blank];
        let first = if symmetric { j } else { 0 };
        let mut any = false;
        for (i, &(gi, ci)) in d.iter().enumerate().skip(first) {
            let v = if symmetric {
                0.5 * (m[(i, j)] + m[(j, i)])
            } else {
                m[(i, j)]
            };
            if v == 0.0 {
                continue;
            }
            any = true;
            // Each term: G, C, A, B (B, the imaginary part, blank); the first term starts
            // in field 6, the next ones in fields 2 and 6 of the continuations.
            fields.extend([Int(gi), Int(ci), Real(v), Blank]);
        }
        if any {
            out.push(("DMIG".to_string(), fields));
        }
    }
    out
}

/// The `GENEL`: `UI` the platform's six DOFs, `UD` the base's, `K` the platform block (lower
/// triangle by columns), `S = T(o - o_B)` by rows.
fn genel(eid: i64, k: &Mat6, o: &Vec3, ob: &Vec3, gp: i64, gb: i64) -> (String, Vec<Field>) {
    let mut f = vec![Int(eid), Blank];
    for c in 1..=6 {
        f.extend([Int(gp), Int(c)]);
    }
    pad_to_line(&mut f);
    f.extend([text("UD"), Blank]);
    for c in 1..=6 {
        f.extend([Int(gb), Int(c)]);
    }
    pad_to_line(&mut f);
    f.push(text("K"));
    for j in 0..6 {
        for i in j..6 {
            f.push(Real(0.5 * (k[(i, j)] + k[(j, i)])));
        }
    }
    pad_to_line(&mut f);
    f.push(text("S"));
    let s = crate::math::transport(&(o - ob));
    for i in 0..6 {
        for j in 0..6 {
            f.push(Real(s[(i, j)]));
        }
    }
    ("GENEL".to_string(), f)
}

/// Blank fields up to the end of the current line of eight data fields.
fn pad_to_line(f: &mut Vec<Field>) {
    while !f.len().is_multiple_of(8) {
        f.push(Blank);
    }
}

/// An equivalent bushing: the point where `K` decouples, its principal axes (columns), the
/// translational and rotational principal stiffnesses.
#[derive(Debug, Clone, PartialEq)]
pub struct Bushing {
    /// The point `c` where `K` has no translation-rotation coupling (m, `{P}`).
    pub point_m: Vec3,
    /// The principal axes, as the columns of a rotation (`{P}` axes).
    pub axes: Mat3,
    /// `K1, K2, K3` (N/m) and `K4, K5, K6` (N m/rad) along and about the axes.
    pub stiffness: [f64; 6],
}

/// The bushing that reproduces `K` (at `o`) exactly, or why none does.
///
/// At `c = o + r`, `K`'s coupling block is `Kc + Kt [r]×` ([`crate::math::transport_matrix`]),
/// zero when `[r]× = -Kt⁻¹ Kc`, which needs `Kt⁻¹ Kc` skew. The axes diagonalise
/// `Kt / ‖Kt‖ + φ Kr / ‖Kr‖` (`φ` the golden ratio, so that no equal eigenvalues arise by
/// accident), and must leave both blocks diagonal. The result is accepted when the bushing's
/// `K` at `o` equals `K` to 1e-10 of its largest term.
pub fn cbush(k: &Mat6, o: &Vec3) -> Result<Bushing, CbushError> {
    let kt: Mat3 = k.fixed_view::<3, 3>(0, 0).into();
    let kc: Mat3 = k.fixed_view::<3, 3>(0, 3).into();
    let x = -kt.try_inverse().ok_or(CbushError::Singular)? * kc;
    let scale = x.amax();
    let sym = (x + x.transpose()) * 0.5;
    if scale > 0.0 && sym.amax() > 1e-10 * scale {
        return Err(CbushError::Coupled {
            relative: sym.amax() / scale,
        });
    }
    let w = (x - x.transpose()) * 0.5;
    let r = Vec3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
    let c = o + r;
    // K at c, from K at o = h = c - r: T(-r)ᵀ K T(-r).
    let kc_at = transport_matrix(k, &(o - c));
    let kt_c: Mat3 = kc_at.fixed_view::<3, 3>(0, 0).into();
    let kr_c: Mat3 = kc_at.fixed_view::<3, 3>(3, 3).into();
    let phi = 0.5 * (1.0 + 5f64.sqrt());
    let mix = kt_c / kt_c.amax() + kr_c * (phi / kr_c.amax().max(f64::MIN_POSITIVE));
    let mut axes: Mat3 = SymmetricEigen::new(mix).eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let dt = axes.transpose() * kt_c * axes;
    let dr = axes.transpose() * kr_c * axes;
    let off = |d: &Mat3| {
        let mut m = 0.0f64;
        for i in 0..3 {
            for j in 0..3 {
                if i != j {
                    m = m.max(d[(i, j)].abs());
                }
            }
        }
        m / d.diagonal().amax().max(f64::MIN_POSITIVE)
    };
    let residue = off(&dt).max(off(&dr));
    if residue > 1e-10 {
        return Err(CbushError::NoCommonAxes { relative: residue });
    }
    let bushing = Bushing {
        point_m: c,
        axes,
        stiffness: [
            dt[(0, 0)],
            dt[(1, 1)],
            dt[(2, 2)],
            dr[(0, 0)],
            dr[(1, 1)],
            dr[(2, 2)],
        ],
    };
    let rebuilt = bushing.stiffness_at(o);
    let misfit = (rebuilt - k).amax() / k.amax();
    if misfit > 1e-10 {
        return Err(CbushError::NoCommonAxes { relative: misfit });
    }
    Ok(bushing)
}

impl Bushing {
    /// The bushing's 6x6 stiffness seen at `o`.
    pub fn stiffness_at(&self, o: &Vec3) -> Mat6 {
        let mut d = Mat6::zeros();
        let r = self.axes;
        let kt =
            r * Matrix3::from_diagonal(&Vec3::new(
                self.stiffness[0],
                self.stiffness[1],
                self.stiffness[2],
            )) * r.transpose();
        let kr =
            r * Matrix3::from_diagonal(&Vec3::new(
                self.stiffness[3],
                self.stiffness[4],
                self.stiffness[5],
            )) * r.transpose();
        d.fixed_view_mut::<3, 3>(0, 0).copy_from(&kt);
        d.fixed_view_mut::<3, 3>(3, 3).copy_from(&kr);
        transport_matrix(&d, &(self.point_m - o))
    }
}

/// The `CORD2R` of the bushing's axes (relative to the hexapod frame), the `CBUSH` with its
/// offset from the platform GRID, and the `PBUSH`.
fn cbush_cards(
    b: &Bushing,
    eid: i64,
    axes_cid: i64,
    cord: i64,
    gp: i64,
    gb: i64,
    o: &Vec3,
) -> Vec<(String, Vec<Field>)> {
    let z = b.axes.column(2);
    let x = b.axes.column(0);
    let s = b.point_m - o;
    vec![
        (
            "CORD2R".into(),
            vec![
                Int(axes_cid),
                Int(cord),
                Real(0.0),
                Real(0.0),
                Real(0.0),
                Real(z[0]),
                Real(z[1]),
                Real(z[2]),
                Real(x[0]),
                Real(x[1]),
                Real(x[2]),
            ],
        ),
        (
            "CBUSH".into(),
            vec![
                Int(eid),
                Int(eid),
                Int(gp),
                Int(gb),
                Blank,
                Blank,
                Blank,
                Int(axes_cid),
                Blank,
                Int(cord),
                Real(s.x),
                Real(s.y),
                Real(s.z),
            ],
        ),
        ("PBUSH".into(), {
            let mut f = vec![Int(eid), text("K")];
            f.extend(b.stiffness.iter().map(|&k| Real(k)));
            f
        }),
    ]
}

/// One card in the chosen format: eight data fields a line (four in large field).
fn card(name: &str, fields: &[Field], format: FieldFormat) -> String {
    let mut out = String::new();
    match format {
        FieldFormat::Free => {
            for (l, chunk) in fields.chunks(8).enumerate() {
                out.push_str(if l == 0 { name } else { "" });
                for f in chunk {
                    out.push(',');
                    out.push_str(&value(f, None));
                }
                out.push('\n');
            }
        }
        FieldFormat::Small => {
            for (l, chunk) in fields.chunks(8).enumerate() {
                let head = if l == 0 { name } else { "" };
                let _ = write!(out, "{head:<8}");
                for f in chunk {
                    let _ = write!(out, "{:>8}", value(f, Some(8)));
                }
                out.push('\n');
            }
        }
        FieldFormat::Large => {
            for (l, chunk) in fields.chunks(4).enumerate() {
                let head = if l == 0 {
                    format!("{name}*")
                } else {
                    "*".to_string()
                };
                let _ = write!(out, "{head:<8}");
                for f in chunk {
                    let _ = write!(out, "{:>16}", value(f, Some(16)));
                }
                out.push('\n');
            }
        }
    }
    out.lines()
        .map(|l| l.trim_end().to_string() + "\n")
        .collect()
}

fn value(f: &Field, width: Option<usize>) -> String {
    match f {
        Int(i) => i.to_string(),
        Real(x) => match width {
            Some(w) => real_in(*x, w),
            None => real_free(*x),
        },
        Field::Text(s) => s.clone(),
        Blank => String::new(),
    }
}

/// All 17 significant digits (the shortest form that reads back to the same `f64`), with a
/// decimal point: `1.25E3`, `0.`.
fn real_free(x: f64) -> String {
    if x == 0.0 {
        return "0.".into();
    }
    let s = format!("{x:e}");
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let mantissa = if mantissa.contains('.') {
        mantissa.to_string()
    } else {
        format!("{mantissa}.")
    };
    if exponent == "0" {
        mantissa
    } else {
        format!("{mantissa}E{exponent}")
    }
}

/// Reads a Nastran real (`1.5-3`, `1.5E-3`, `.25`, `-3.`) as `f64`.
pub fn parse_real(s: &str) -> Option<f64> {
    let t = s.trim();
    if let Ok(v) = t.parse() {
        return Some(v);
    }
    // An exponent without `E`: the last sign that is not the first character.
    let pos = t
        .char_indices()
        .skip(1)
        .filter(|(_, c)| *c == '+' || *c == '-')
        .map(|(i, _)| i)
        .last()?;
    format!("{}e{}", &t[..pos], &t[pos..]).parse().ok()
}

/// The representation of `x` within `width` characters that reads back nearest to `x`:
/// fixed-point or mantissa-exponent (with or without `E`, without a leading zero).
fn real_in(x: f64, width: usize) -> String {
    if x == 0.0 {
        return "0.".into();
    }
    let mut best: Option<(f64, String)> = None;
    let mut consider = |s: String| {
        if s.len() > width || !s.contains('.') {
            return;
        }
        let Some(v) = parse_real(&s) else { return };
        let err = (v - x).abs();
        let better = match &best {
            None => true,
            Some((e, b)) => err < *e || (err == *e && s.len() < b.len()),
        };
        if better {
            best = Some((err, s));
        }
    };
    for p in 0..=17 {
        // Mantissa and exponent: "1.2345e-5" -> "1.2345-5" and "1.2345E-5".
        let s = format!("{x:.p$e}");
        if let Some((m, e)) = s.split_once('e') {
            let m = if m.contains('.') {
                m.to_string()
            } else {
                format!("{m}.")
            };
            let e = if e.starts_with('-') {
                e.to_string()
            } else {
                format!("+{e}")
            };
            consider(format!("{m}{e}"));
            consider(format!("{m}E{e}"));
        }
        // Fixed point, without the leading zero of |x| < 1.
        let f = format!("{x:.p$}");
        let f = if p == 0 { format!("{f}.") } else { f };
        let short = f.replacen("0.", ".", 1);
        if f.starts_with("0.") || f.starts_with("-0.") {
            consider(short);
        }
        consider(f);
    }
    best.map_or_else(|| "0.".into(), |(_, s)| s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_fit_their_fields_and_read_back_nearest() {
        for &x in &[
            1.0,
            -1.0,
            123456789.0,
            -0.000123456789,
            6.02214076e23,
            -1.6e-19,
            0.1,
            1.0 / 3.0,
            -98765.4321,
        ] {
            let s8 = real_in(x, 8);
            let s16 = real_in(x, 16);
            assert!(s8.len() <= 8 && s16.len() <= 16, "{s8} {s16}");
            let r8 = (parse_real(&s8).unwrap() - x).abs() / x.abs();
            let r16 = (parse_real(&s16).unwrap() - x).abs() / x.abs();
            assert!(r8 < 5e-4, "{x}: {s8} {r8:e}");
            assert!(r16 < 5e-12, "{x}: {s16} {r16:e}");
            assert_eq!(parse_real(&real_free(x)), Some(x));
        }
        assert_eq!(real_in(1.5e-3, 8), "1.5-3");
        assert_eq!(parse_real("-.25+2"), Some(-25.0));
    }

    #[test]
    fn a_bushing_rebuilds_a_decoupled_stiffness_and_refuses_a_coupled_one() {
        let model = Model::athena();
        let k = model.stiffness().matrix;
        let b = cbush(&k, &model.reference_m).unwrap();
        let rel = (b.stiffness_at(&model.reference_m) - k).amax() / k.amax();
        assert!(rel < 1e-12, "{rel:e}");
        // A coupling that is not skew: a symmetric Kt⁻¹ Kc.
        let mut coupled = k;
        let extra = Mat3::new(1.0, 0.2, 0.0, 0.2, 0.5, 0.0, 0.0, 0.0, 0.1) * (1e-3 * k.amax());
        let mut c = coupled.fixed_view_mut::<3, 3>(0, 3);
        c += extra;
        let mut c = coupled.fixed_view_mut::<3, 3>(3, 0);
        c += extra.transpose();
        assert!(matches!(
            cbush(&coupled, &model.reference_m),
            Err(CbushError::Coupled { .. })
        ));
    }
}
