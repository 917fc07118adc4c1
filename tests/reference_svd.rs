//! Singular values near singularities: lci = σmin/σmax must be right to 1e-9 even when σmin is
//! 1e-8 of σmax (DESIGN §3). Matrices J = U·diag(σ)·Vᵀ are built from random rotations, so the
//! true σ are known. A closed-form eigen-solver on JᵀJ, written here for the purpose, misses
//! the bound on the same matrices: the test tells the two approaches apart, so it can fail.

use deltaspace_model::singular_values3;
use glam::{DMat3, DQuat, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const LCI_TOL: f64 = 1e-9;

/// σ sets, descending: well-conditioned, near-singular down to 1e-9, and exactly rank-deficient.
const SIGMAS: [[f64; 3]; 7] = [
    [1.0, 0.7, 0.3],
    [1.0, 1e-3, 1e-8],
    [2.5, 1.0, 1e-8],
    [1.0, 1e-8, 1e-8],
    [3.0, 3.0, 2e-9],
    [1.0, 1e-4, 1e-9],
    [1.7, 0.4, 0.0],
];

/// A uniformly random rotation (random unit quaternion by rejection from the 4-ball).
fn random_rotation(rng: &mut ChaCha8Rng) -> DMat3 {
    loop {
        let [x, y, z, w]: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let q = DQuat::from_xyzw(x, y, z, w);
        let norm = q.length();
        if (0.1..=1.0).contains(&norm) {
            return DMat3::from_quat(q / norm);
        }
    }
}

/// Rows of J = U·diag(σ)·Vᵀ.
fn matrix_with_singular_values(rng: &mut ChaCha8Rng, sigma: [f64; 3]) -> [DVec3; 3] {
    let u = random_rotation(rng);
    let v = random_rotation(rng);
    let j = u * DMat3::from_diagonal(DVec3::from_array(sigma)) * v.transpose();
    [j.row(0), j.row(1), j.row(2)]
}

/// Test-only: eigenvalues of the symmetric 3×3 JᵀJ by the trigonometric closed form (Smith
/// 1961), square-rooted. This is the route `linalg.rs` explains it does not take.
fn closed_form_singular_values(rows: [DVec3; 3]) -> [f64; 3] {
    let cols = [
        DVec3::new(rows[0].x, rows[1].x, rows[2].x),
        DVec3::new(rows[0].y, rows[1].y, rows[2].y),
        DVec3::new(rows[0].z, rows[1].z, rows[2].z),
    ];
    let a: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| cols[i].dot(cols[k])));
    let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let mean = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    let spread = (a[0][0] - mean).powi(2) + (a[1][1] - mean).powi(2) + (a[2][2] - mean).powi(2);
    let p = ((spread + 2.0 * off) / 6.0).sqrt();
    let mut eigen = if p == 0.0 {
        [mean; 3]
    } else {
        let b: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|k| (a[i][k] - if i == k { mean } else { 0.0 }) / p)
        });
        let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
            - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
            + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
        let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
        let largest = mean + 2.0 * p * phi.cos();
        let smallest = mean + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
        [largest, 3.0 * mean - largest - smallest, smallest]
    };
    eigen.sort_by(|x, y| y.total_cmp(x));
    eigen.map(|lambda| lambda.max(0.0).sqrt())
}

fn lci(sigma: [f64; 3]) -> f64 {
    sigma[2] / sigma[0]
}

#[test]
fn jacobi_singular_values_give_lci_to_1e9_near_singularities() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5_1e9);
    let mut worst_lci: f64 = 0.0;
    let mut worst_closed_form: f64 = 0.0;
    let mut closed_form_misses = 0;
    let mut near_singular = 0;
    for sigma in SIGMAS {
        for _ in 0..2_000 {
            let rows = matrix_with_singular_values(&mut rng, sigma);
            let found = singular_values3(rows);
            for k in 0..3 {
                // One-sided Jacobi keeps every σ to a few ε·σmax.
                assert!(
                    (found[k] - sigma[k]).abs() <= 1e-13 * sigma[0],
                    "σ{k}: {found:?} vs {sigma:?}"
                );
            }
            let error = (lci(found) - lci(sigma)).abs();
            assert!(error <= LCI_TOL, "lci {} vs {}", lci(found), lci(sigma));
            worst_lci = worst_lci.max(error);
            if lci(sigma) <= 1e-8 {
                near_singular += 1;
                let closed = (lci(closed_form_singular_values(rows)) - lci(sigma)).abs();
                worst_closed_form = worst_closed_form.max(closed);
                closed_form_misses += usize::from(closed > LCI_TOL);
            }
        }
    }
    println!(
        "lci error: Jacobi {worst_lci:.2e}, closed form on JᵀJ {worst_closed_form:.2e} \
         ({closed_form_misses} of {near_singular} near-singular matrices miss 1e-9)"
    );
    // The same bound rejects the closed form: σmin² is lost in ε·σmax² rounding.
    assert!(worst_closed_form > 10.0 * LCI_TOL, "{worst_closed_form:e}");
    assert!(
        2 * closed_form_misses > near_singular,
        "{closed_form_misses}/{near_singular}"
    );
}

#[test]
fn closed_form_agrees_where_well_conditioned() {
    // So the closed form's failure above is conditioning, not a wrong formula.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2_000 {
        let sigma = [1.0, 0.7, 0.3];
        let found = closed_form_singular_values(matrix_with_singular_values(&mut rng, sigma));
        for k in 0..3 {
            assert!((found[k] - sigma[k]).abs() <= 1e-12, "{found:?}");
        }
    }
}
