//! One frame's fit: Levenberg–Marquardt on the weighted least-squares cost of
//! `super::jacobian` (Marquardt 1963; Nocedal & Wright 2006 §10.3), with the damping scaled by
//! the diagonal of JᵀWJ, from the previous frame's solution. Allocates nothing.

use super::cholesky::solve_in_place;
use super::jacobian::{apply_increment, cost, normal_equations};
use super::workspace::{Problem, Workspace};
use crate::kinematics::Configuration;

/// The damping's start, bounds and factors.
const LAMBDA_START: f64 = 1e-3;
const LAMBDA_MIN: f64 = 1e-12;
const LAMBDA_MAX: f64 = 1e10;
/// A floor on the damped diagonal, relative to its largest entry (keeps a coordinate that no
/// marker or prior constrains solvable).
const DIAGONAL_FLOOR: f64 = 1e-12;

/// Fit `cfg` (on entry the start, on exit the solution) to the targets in `ws`, at most
/// `max_iterations` accepted or refused steps; stops when the largest step entry is below
/// `tolerance` (m or rad). Returns the number of iterations.
pub(super) fn fit_frame(
    problem: &Problem,
    cfg: &mut Configuration,
    ws: &mut Workspace,
    max_iterations: usize,
    tolerance: f64,
) -> usize {
    let n = ws.n;
    let mut c = cost(problem, cfg, ws);
    let mut lambda = LAMBDA_START;
    let mut fresh = false;
    for it in 0..max_iterations {
        if !fresh {
            normal_equations(problem, cfg, ws);
            fresh = true;
        }
        let dmax = (0..n)
            .map(|u| ws.h[u * n + u])
            .fold(0.0, f64::max)
            .max(1e-30);
        ws.a.copy_from_slice(&ws.h);
        for u in 0..n {
            let d = ws.h[u * n + u].max(DIAGONAL_FLOOR * dmax);
            ws.a[u * n + u] += lambda * d + if ws.h[u * n + u] == 0.0 { d } else { 0.0 };
        }
        for u in 0..n {
            ws.delta[u] = -ws.g[u];
        }
        if !solve_in_place(&mut ws.a, n, &mut ws.delta) {
            lambda *= 10.0;
            if lambda > LAMBDA_MAX {
                return it + 1;
            }
            continue;
        }
        let step = ws.delta.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        let mut trial = std::mem::replace(
            &mut ws.trial,
            Configuration {
                p_OO1_0: nalgebra::Vector3::zeros(),
                S_JK: Vec::new(),
            },
        );
        apply_increment(cfg, &ws.delta, &mut trial);
        let c_new = cost(problem, &trial, ws);
        if c_new <= c {
            std::mem::swap(cfg, &mut trial);
            ws.trial = trial;
            c = c_new;
            lambda = (lambda / 3.0).max(LAMBDA_MIN);
            fresh = false;
            if step < tolerance {
                return it + 1;
            }
        } else {
            ws.trial = trial;
            lambda *= 4.0;
            if lambda > LAMBDA_MAX || step < tolerance {
                return it + 1;
            }
        }
    }
    max_iterations
}
