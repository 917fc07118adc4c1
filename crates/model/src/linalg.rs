//! Singular values of 3×3 matrices by one-sided (Hestenes) Jacobi rotations, written over
//! lanes: `W` matrices side by side in structure-of-arrays form, so that the compiler
//! vectorises the rotations across matrices. The single matrix is the one-lane case.
//!
//! The closed-form route (eigenvalues of JᵀJ) squares the condition number: σmin² carries an
//! absolute error of about ε·σmax², so σmin is only good to √ε·σmax ≈ 1e-8·σmax and lci is
//! wrong in the 9th digit near a singularity. Orthogonalising the rows directly keeps σmin to
//! about ε·σmax, which is what the reference needs. `shaders/kinematics.wgsl` runs the same
//! rotations, branch-free, with a fixed count of three sweeps.
//!
//! Every lane gets exactly the result it would get alone: a pair already orthogonal (to
//! working precision) is left as it is, so a lane that has converged is a fixed point of
//! further sweeps, and the sweeps go on only while some lane still rotates.

use glam::DVec3;

/// Sweeps after which the f64 iteration stops even if a pair is not yet orthogonal.
/// Quadratic convergence makes 6 ample for 3×3; the loop usually exits after 3–4.
const MAX_SWEEPS: usize = 12;

/// `W` 3×3 matrices by lanes: `rows[r][c][lane]` is row r, column c of matrix `lane`.
pub type RowLanes<const W: usize> = [[[f64; W]; 3]; 3];

/// Singular values of the matrix whose rows are `rows`, in descending order.
pub fn singular_values3(rows: [DVec3; 3]) -> [f64; 3] {
    let mut lanes: RowLanes<1> = rows.map(|row| row.to_array().map(|value| [value]));
    let [sigma] = singular_values3_lanes(&mut lanes);
    sigma
}

/// Singular values of each lane's matrix, in descending order; `rows` is overwritten with
/// the orthogonalised rows.
#[inline(always)]
pub fn singular_values3_lanes<const W: usize>(rows: &mut RowLanes<W>) -> [[f64; 3]; W] {
    for _ in 0..MAX_SWEEPS {
        let [r0, r1, r2] = &mut *rows;
        let mut rotated = orthogonalise_pair(r0, r1);
        rotated |= orthogonalise_pair(r0, r2);
        rotated |= orthogonalise_pair(r1, r2);
        if !rotated {
            break;
        }
    }
    let mut sigma = [[0.0; 3]; W];
    for (lane, sigma) in sigma.iter_mut().enumerate() {
        let length = |r: usize| {
            let row = &rows[r];
            DVec3::new(row[0][lane], row[1][lane], row[2][lane]).length()
        };
        *sigma = sorted_descending([length(0), length(1), length(2)]);
    }
    sigma
}

/// `values` in descending [`f64::total_cmp`] order, by three branch-free exchanges on the
/// total order's integer keys, so that the loop over lanes vectorises.
#[inline(always)]
fn sorted_descending([a, b, c]: [f64; 3]) -> [f64; 3] {
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        bits ^ (((bits >> 63) as u64) >> 1) as i64
    };
    let exchange = |hi: f64, lo: f64| {
        if key(lo) > key(hi) {
            (lo, hi)
        } else {
            (hi, lo)
        }
    };
    let (a, b) = exchange(a, b);
    let (b, c) = exchange(b, c);
    let (a, b) = exchange(a, b);
    [a, b, c]
}

/// One Jacobi rotation making rows `a` and `b` of each lane orthogonal (`a[c][lane]` is
/// column c). Returns false if they already are in every lane (to working precision), so
/// that the sweep loop knows when to stop; then it changes nothing and costs three dot
/// products. Branch-free across lanes: every lane computes the rotation, and a lane whose
/// pair is orthogonal keeps its rows.
#[inline(always)]
fn orthogonalise_pair<const W: usize>(a: &mut [[f64; W]; 3], b: &mut [[f64; W]; 3]) -> bool {
    let (mut alpha, mut beta, mut gamma) = ([0.0; W], [0.0; W], [0.0; W]);
    let mut orthogonal = [false; W];
    let mut rotating = 0u8;
    for lane in 0..W {
        let (ax, ay, az) = (a[0][lane], a[1][lane], a[2][lane]);
        let (bx, by, bz) = (b[0][lane], b[1][lane], b[2][lane]);
        alpha[lane] = ax * ax + ay * ay + az * az;
        beta[lane] = bx * bx + by * by + bz * bz;
        gamma[lane] = ax * bx + ay * by + az * bz;
        // |γ| ≤ ε·√(αβ), squared.
        let g = gamma[lane];
        orthogonal[lane] = g * g <= f64::EPSILON * f64::EPSILON * (alpha[lane] * beta[lane]);
        rotating |= !orthogonal[lane] as u8;
    }
    if rotating == 0 {
        return false;
    }
    for lane in 0..W {
        // The textbook t = sign(ζ)/(|ζ| + √(1 + ζ²)), ζ = (β − α)/(2γ), with numerator and
        // denominator multiplied by 2|γ|: t = n/d, no overflow of ζ² where γ is tiny (its
        // limit, 1/(2ζ), comes out as it is). Then c = 1/√(1 + t²) = d/√(d² + n²), s = c·t.
        let difference = beta[lane] - alpha[lane];
        let n = 1.0f64.copysign(difference) * (2.0 * gamma[lane]);
        let d =
            difference.abs() + (difference * difference + 4.0 * gamma[lane] * gamma[lane]).sqrt();
        let r = 1.0 / (d * d + n * n).sqrt();
        let (c, s) = (d * r, n * r);
        for axis in 0..3 {
            let (x, y) = (a[axis][lane], b[axis][lane]);
            let keep = orthogonal[lane];
            a[axis][lane] = if keep { x } else { c * x - s * y };
            b[axis][lane] = if keep { y } else { s * x + c * y };
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::sorted_descending;

    /// Triples of ordinary and special values, each with its sort by `total_cmp`.
    fn triples() -> Vec<[f64; 3]> {
        let values = [
            0.0,
            -0.0,
            1.5,
            1.5,
            -2.0,
            f64::INFINITY,
            f64::NAN,
            -f64::NAN,
            3e-300,
            7.25,
        ];
        let mut out = Vec::new();
        for &a in &values {
            for &b in &values {
                for &c in &values {
                    out.push([a, b, c]);
                }
            }
        }
        out
    }

    fn bits(values: [f64; 3]) -> [u64; 3] {
        values.map(f64::to_bits)
    }

    #[test]
    fn the_exchanges_sort_as_total_cmp_does() {
        for triple in triples() {
            let mut expected = triple;
            expected.sort_by(|a, b| b.total_cmp(a));
            assert_eq!(
                bits(sorted_descending(triple)),
                bits(expected),
                "{triple:?}"
            );
        }
    }

    #[test]
    fn the_sort_check_can_fail() {
        let ascending = |mut t: [f64; 3]| {
            t.sort_by(|a, b| a.total_cmp(b));
            t
        };
        assert!(triples()
            .into_iter()
            .any(|t| bits(sorted_descending(t)) != bits(ascending(t))));
    }
}
