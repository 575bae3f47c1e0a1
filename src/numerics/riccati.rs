//! The continuous-time algebraic Riccati equation and the linear-quadratic regulator.
//!
//! The stabilising solution S of
//!
//! ```text
//! Aᵀ S + S A − S B R⁻¹ Bᵀ S + Q = 0
//! ```
//!
//! is found by the matrix sign function of the Hamiltonian (Roberts 1980; Byers 1987, "Solving
//! the algebraic Riccati equation with the matrix sign function", Linear Algebra Appl. 85,
//! 267–279): with H = [A, G; Q, −Aᵀ], G = B R⁻¹ Bᵀ, the Newton iteration
//! Z ← ½ (Z/c + c Z⁻¹), c = |det Z|^{1/2n} (determinant scaling), converges quadratically to
//! W = sign(H), and S solves the overdetermined (consistent) system
//! [W₁₂; W₂₂ + I] S = [W₁₁ + I; W₂₁] (Byers 1987 eq. 6, solved by least squares through an SVD).
//! The method needs no eigenvector ordering (nalgebra's real Schur form is unordered) and is
//! backward stable for the small, well-conditioned plants of a pitch autopilot. Every solution
//! is checked: the residual of the equation, S symmetric, and A − B K stable.
//!
//! The gain of the regulator u = −K x minimising ∫ (xᵀQx + uᵀRu) dt is K = R⁻¹ Bᵀ S, and the
//! closed-loop poles are the eigenvalues of A − B K (e.g. MATLAB's `[K,S,E] = lqr(A,B,Q,R)`,
//! which Radulescu 2016 §9 uses).

use nalgebra::{Complex, DMatrix};

use super::NumericsError;

/// A regulator: the gain, the Riccati solution and the closed-loop poles.
#[derive(Clone, Debug, PartialEq)]
pub struct Lqr {
    /// K = R⁻¹ Bᵀ S (m × n): u = −K x.
    pub k: DMatrix<f64>,
    /// The stabilising solution S of the Riccati equation (n × n, symmetric).
    pub s: DMatrix<f64>,
    /// The eigenvalues of A − B K, sorted by real part (most negative first).
    pub poles: Vec<Complex<f64>>,
}

fn err(message: impl Into<String>) -> NumericsError {
    NumericsError::Riccati(message.into())
}

/// The eigenvalues of a real square matrix, sorted by real part, then imaginary part.
pub fn eigenvalues(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut v: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

/// The stabilising solution of Aᵀ S + S A − S B R⁻¹ Bᵀ S + Q = 0 (module docs: the matrix
/// sign function, Byers 1987). Fails when the data are malformed (shapes, R not positive
/// definite, non-finite entries) or when no stabilising solution exists ((A, B) not
/// stabilisable, or (Q, A) with an unobservable mode on the imaginary axis).
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, NumericsError> {
    let n = a.nrows();
    let m = b.ncols();
    if n == 0 || a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(err(format!(
            "shapes A {:?}, B {:?}, Q {:?}, R {:?} do not fit (A n×n, B n×m, Q n×n, R m×m)",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    if [a, b, q, r]
        .iter()
        .any(|x| x.iter().any(|v| !v.is_finite()))
    {
        return Err(err("a matrix has a non-finite entry"));
    }
    let r_chol = r
        .clone()
        .cholesky()
        .ok_or_else(|| err("R is not positive definite"))?;
    let g = b * r_chol.solve(&b.transpose());
    // H = [A, G; Q, −Aᵀ] (Byers 1987 eq. 2, with the sign convention whose sign function gives
    // S from [W₁₂; W₂₂ + I] S = [W₁₁ + I; W₂₁]).
    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&g);
    z.view_mut((n, 0), (n, n)).copy_from(q);
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let p = (2 * n) as f64;
    let mut converged = false;
    for _ in 0..100 {
        let det = z.determinant();
        if det == 0.0 || !det.is_finite() {
            return Err(err(
                "the Hamiltonian has an eigenvalue on the imaginary axis: no stabilising solution ((A, B) not stabilisable, or (Q, A) not detectable)",
            ));
        }
        let c = det.abs().powf(-1.0 / p);
        let zs = &z * c;
        let inv = zs
            .clone()
            .try_inverse()
            .ok_or_else(|| err("the sign iteration met a singular matrix"))?;
        let next = (&zs + inv) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(err(
            "the matrix sign iteration did not converge in 100 steps (an eigenvalue of the Hamiltonian near the imaginary axis)",
        ));
    }
    let id = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + &id));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(z.view((0, 0), (n, n)) + &id));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&z.view((n, 0), (n, n)));
    let s = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| err(format!("the least-squares solve for S failed: {e}")))?;
    // Symmetrise (S is symmetric in exact arithmetic) and check the equation.
    let s = (&s + s.transpose()) * 0.5;
    let residual = a.transpose() * &s + &s * a - &s * &g * &s + q;
    let scale = (a.transpose() * &s).norm() + q.norm() + (&s * &g * &s).norm();
    if residual.norm() > 1e-8 * scale.max(f64::MIN_POSITIVE) {
        return Err(err(format!(
            "the solution does not satisfy the equation (relative residual {:e})",
            residual.norm() / scale
        )));
    }
    Ok(s)
}

/// The linear-quadratic regulator of (A, B) for the weights Q and R (module docs).
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Lqr, NumericsError> {
    let s = care(a, b, q, r)?;
    let r_chol = r
        .clone()
        .cholesky()
        .ok_or_else(|| err("R is not positive definite"))?;
    let k = r_chol.solve(&(b.transpose() * &s));
    let poles = eigenvalues(&(a - b * &k));
    if poles.iter().any(|p| p.re >= 0.0) {
        return Err(err(
            "the Riccati solution does not stabilise A − B K (no stabilising solution)",
        ));
    }
    Ok(Lqr { k, s, poles })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The double integrator x'' = u with Q = I, R = 1 has the closed form
    /// S = [√3, 1; 1, √3], K = [1, √3] (e.g. Anderson & Moore 1990 §3.3).
    #[test]
    fn double_integrator_closed_form() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::identity(1, 1);
        let l = lqr(&a, &b, &q, &r).unwrap();
        let s3 = 3f64.sqrt();
        let s_exact = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
        assert!((&l.s - s_exact).norm() < 1e-12, "{}", l.s);
        assert!((l.k[(0, 0)] - 1.0).abs() < 1e-12 && (l.k[(0, 1)] - s3).abs() < 1e-12);
        // Closed-loop poles: s² + √3 s + 1 = 0.
        for p in &l.poles {
            assert!((p.re + s3 / 2.0).abs() < 1e-12 && (p.im.abs() - 0.5).abs() < 1e-12);
        }
    }

    /// A scalar unstable plant x' = a x + b u: S = (a + √(a² + b² q / r)) r / b².
    #[test]
    fn scalar_unstable_plant_closed_form() {
        let (a, b, q, r) = (2.0, 0.5, 3.0, 0.7);
        let l = lqr(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap();
        let s = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
        assert!((l.s[(0, 0)] - s).abs() < 1e-10 * s);
        assert!((l.poles[0].re + (a * a + b * b * q / r).sqrt()).abs() < 1e-10);
    }

    #[test]
    fn no_stabilising_solution_is_an_error() {
        // An unstable mode the input cannot reach.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::identity(1, 1);
        assert!(lqr(&a, &b, &q, &r).is_err());
        // R not positive definite, shapes that do not fit.
        assert!(care(&a, &b, &q, &DMatrix::from_element(1, 1, -1.0)).is_err());
        assert!(care(&a, &q, &q, &DMatrix::identity(1, 1)).is_err());
    }
}
