//! Singular values of a 3×3 matrix by one-sided (Hestenes) Jacobi rotations.
//!
//! The closed-form route (eigenvalues of JᵀJ) squares the condition number: σmin² carries an
//! absolute error of about ε·σmax², so σmin is only good to √ε·σmax ≈ 1e-8·σmax and lci is
//! wrong in the 9th digit near a singularity. Orthogonalising the rows directly keeps σmin to
//! about ε·σmax, which is what the reference needs. `shaders/kinematics.wgsl` runs the same
//! rotations, branch-free, with a fixed count of three sweeps.

use glam::DVec3;

/// Sweeps after which the f64 iteration stops even if a pair is not yet orthogonal.
/// Quadratic convergence makes 6 ample for 3×3; the loop usually exits after 3–4.
const MAX_SWEEPS: usize = 12;

/// Singular values of the matrix whose rows are `rows`, in descending order.
pub fn singular_values3(rows: [DVec3; 3]) -> [f64; 3] {
    let mut v = rows;
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            rotated |= orthogonalise_pair(&mut v, i, j);
        }
        if !rotated {
            break;
        }
    }
    let mut sigma = [v[0].length(), v[1].length(), v[2].length()];
    sigma.sort_by(|a, b| b.total_cmp(a));
    sigma
}

/// One Jacobi rotation making rows `i` and `j` orthogonal. Returns false if they already are
/// (to working precision), so that the sweep loop knows when to stop.
fn orthogonalise_pair(v: &mut [DVec3; 3], i: usize, j: usize) -> bool {
    let alpha = v[i].length_squared();
    let beta = v[j].length_squared();
    let gamma = v[i].dot(v[j]);
    if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
        return false;
    }
    let zeta = (beta - alpha) / (2.0 * gamma);
    // For huge |ζ| the textbook form overflows ζ²; its limit is 1/(2ζ).
    let t = if zeta.abs() > 1e150 {
        0.5 / zeta
    } else {
        zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
    };
    let c = 1.0 / (1.0 + t * t).sqrt();
    let s = c * t;
    let (a, b) = (v[i], v[j]);
    v[i] = c * a - s * b;
    v[j] = s * a + c * b;
    true
}
