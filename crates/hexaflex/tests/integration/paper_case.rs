//! The paper's case study (Table A1): every printed number that reproduces.

use approx::assert_relative_eq;
use hexaflex::dof::LOAD_NAMES;
use hexaflex::{Analysis, Model};

/// Eq. 28 (units of 1e7), with the coupling signs of this crate's convention (`z` from base to
/// platform): the paper prints the same magnitudes with both coupling pairs negated, which is
/// the hexapod seen from a frame rotated 180° about x (`PAPER-NOTES.md`). With `K[x][ry] > 0`,
/// a static force along +x moves the platform along +x and tilts it about -y.
const EQ28_MAGNITUDES: [[f64; 6]; 6] = [
    [0.6246, 0.0, 0.0, 0.0, 0.4130, 0.0],
    [0.0, 0.6246, 0.0, -0.4130, 0.0, 0.0],
    [0.0, 0.0, 4.8822, 0.0, 0.0, 0.0],
    [0.0, -0.4130, 0.0, 3.5152, 0.0, 0.0],
    [0.4130, 0.0, 0.0, 0.0, 3.5152, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 1.6591],
];

fn analysis() -> Analysis {
    Analysis::try_new(&Model::athena(), 0.01).unwrap()
}

#[test]
fn axial_leg_stiffness_is_ea_over_l() {
    for k in Model::athena().axial_stiffnesses_n_per_m() {
        // Paper: 1.0219e7 N/m.
        assert_relative_eq!(k, 1.0219e7, max_relative = 0.5e-4);
    }
}

#[test]
fn derived_geometry_matches_table_a1() {
    let model = Model::athena();
    let (_, d) = model.geometry.six_three().unwrap();
    // Table A1 (rounded): s/2 = 297 mm (printed as s), α = 51°, d = 86 mm, h = 611 mm, γ = 27°.
    assert_eq!((d.bipod_base_length_m / 2.0 * 1e3).round(), 297.0);
    assert_eq!(d.bipod_angle_rad.to_degrees().round(), 51.0);
    assert_eq!((d.offset_m * 1e3).round(), 86.0);
    assert_eq!((d.height_m * 1e3).round(), 611.0);
    assert_eq!(d.leg_angle_rad.to_degrees().round(), 27.0);
}

#[test]
fn stiffness_matches_eq28_in_magnitude_with_our_sign_convention() {
    let k = analysis().stiffness.matrix / 1e7;
    for i in 0..6 {
        for j in 0..6 {
            let expected = EQ28_MAGNITUDES[i][j];
            if expected == 0.0 {
                assert!(
                    k[(i, j)].abs() < 1e-9,
                    "K[{i}][{j}] = {} should vanish",
                    k[(i, j)]
                );
            } else {
                // Within the paper's four printed digits (0.05%).
                assert_relative_eq!(k[(i, j)], expected, max_relative = 5e-4);
            }
        }
    }
}

#[test]
fn frequencies_match_eq30() {
    let f = analysis().modes.frequencies_hz();
    // Eq. 30 lists 120, 120, 352, 400, 400, 193 Hz in DOF order; sorted they are these
    // (values from PAPER-NOTES.md, recomputed independently).
    let expected = [120.2847, 120.2847, 193.2751, 351.6652, 399.7358, 399.7358];
    for (got, want) in f.iter().zip(expected) {
        assert_relative_eq!(*got, want, max_relative = 1e-6);
    }
    let rounded: Vec<f64> = f.iter().map(|x| x.round()).collect();
    assert_eq!(rounded, [120.0, 120.0, 193.0, 352.0, 400.0, 400.0]);
}

/// Table A2's structure: which outputs oscillate, at which frequencies, for each input.
#[test]
fn oscillation_table_has_the_structure_of_table_a2() {
    let a = analysis();
    let f = a.modes.frequencies_hz();
    let (f1, f3_sorted, f4_sorted, f5) = (f[0], f[2], f[3], f[4]);
    // (input, [(output dof, primary frequency, secondary frequency or none)])
    // (output dof, primary frequency, secondary frequency if any)
    type Row = (usize, f64, Option<f64>);
    let table: [(&str, &[Row]); 6] = [
        ("fx", &[(0, f1, Some(f5)), (4, f1, Some(f5))]),
        ("fy", &[(1, f1, Some(f5)), (3, f1, Some(f5))]),
        ("fz", &[(2, f4_sorted, None)]),
        ("tx", &[(3, f5, Some(f1)), (1, f5, Some(f1))]),
        ("ty", &[(4, f5, Some(f1)), (0, f5, Some(f1))]),
        ("tz", &[(5, f3_sorted, None)]),
    ];
    for (k, (input, rows)) in table.iter().enumerate() {
        assert_eq!(LOAD_NAMES[k], *input);
        let response = &a.table_a2[k];
        let active: Vec<usize> = (0..6).filter(|&d| !response.terms(d).is_empty()).collect();
        let mut expected_active: Vec<usize> = rows.iter().map(|r| r.0).collect();
        expected_active.sort();
        assert_eq!(active, expected_active, "outputs excited by {input}");
        for &(dof, primary, secondary) in rows.iter() {
            let terms = response.terms(dof);
            let mut by_size = terms.to_vec();
            by_size.sort_by(|a, b| b.amplitude.abs().total_cmp(&a.amplitude.abs()));
            match secondary {
                Some(sec) => {
                    assert_eq!(terms.len(), 2, "{input} -> dof {dof}");
                    // The directly excited DOF rings mostly at the input's own mode.
                    if dof == k {
                        assert_relative_eq!(by_size[0].frequency_hz, primary, max_relative = 1e-9);
                        assert_relative_eq!(by_size[1].frequency_hz, sec, max_relative = 1e-9);
                    }
                }
                None => {
                    assert_eq!(terms.len(), 1);
                    assert_relative_eq!(terms[0].frequency_hz, primary, max_relative = 1e-9);
                }
            }
        }
    }
}

/// The amplitudes of Table A2 from an independent closed form. For `fx`, the x-ry block
/// `K_b = [[kxx, kxr], [kxr, krr]]`, `M_b = diag(m, J)` is a 2-DOF system; its impulse response
/// at x to an impulse `p` is `Σ_j φ_xj² p / ω_j sin(ω_j t)` with φ the mass-normalised 2x2 modes,
/// computed here by hand from the 2x2 characteristic polynomial.
#[test]
fn fx_amplitudes_match_a_hand_solved_two_dof_system() {
    let a = analysis();
    let k = &a.stiffness.matrix;
    let (kxx, kxr, krr) = (k[(0, 0)], k[(0, 4)], k[(4, 4)]);
    let (m, j) = (10.0, 5.62);
    // det(K - λ M) = 0: m J λ² - (kxx J + krr m) λ + (kxx krr - kxr²) = 0.
    let (qa, qb, qc) = (m * j, -(kxx * j + krr * m), kxx * krr - kxr * kxr);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let p = 0.01;
    let mut expected = Vec::new();
    for lambda in [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)] {
        // Mode shape [1, r] with (kxx - λ m) + kxr r = 0, then mass-normalised.
        let r = -(kxx - lambda * m) / kxr;
        let norm2 = m + j * r * r;
        let omega = lambda.sqrt();
        let x_amp = p / norm2 / omega; // φ_x² p / ω with φ_x = 1/sqrt(norm2)
        let ry_amp = r * p / norm2 / omega;
        expected.push((omega / std::f64::consts::TAU, x_amp, ry_amp));
    }
    let response = &a.table_a2[0];
    for (dof, pick) in [(0usize, 1usize), (4, 2)] {
        let terms = response.terms(dof);
        for (t, e) in terms.iter().zip(&expected) {
            assert_relative_eq!(t.frequency_hz, e.0, max_relative = 1e-12);
            let want = if pick == 1 { e.1 } else { e.2 };
            assert_relative_eq!(t.amplitude, want, max_relative = 1e-10);
        }
    }
}
