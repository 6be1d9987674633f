//! Frequency-domain buffeting of the linearized bridge (MODEL.md §9.5): the linear system of
//! MODEL.md §6 (absorbers included) driven by the linearized gust loads,
//!
//! ż = A(U) z + B Q(t),  Q_j = Σ_g w_g φ_j(x_g) [F_u u_g + F_w w_g, …],
//!
//! with H(f) = (iω̂ I − A)⁻¹ B, ω̂ = 2πf/ω. Two solutions:
//! - **ensemble**: the response PSD S(f) = l² c H S_Q H* cᵀ from the target spectra and the
//!   Davenport coherence, S_Q = Σ_c S_c(f) Φ_c C_c(f) Φ_cᵀ (c = u, w), and its integral;
//! - **realization**: the exact steady-state response of the linear system to one generated
//!   field (its Fourier coefficients at the field's frequencies), as a time series over the
//!   field's period — what a time-domain run of that field must converge to once its start-up
//!   transient has decayed.

use crate::absorber::AbsorberArray;
use crate::bridge::Bridge;
use crate::complex::C64;
use crate::galerkin::basis;
use crate::linear::LinearSystem;
use crate::physics::turbulence::{davenport_coherence, Component, WindField};
use crate::quadrature::gauss_legendre;
use crate::turbulence_config::TurbulenceConfig;
use nalgebra::{DMatrix, DVector};
use realfft::RealFftPlanner;

/// The linearized bridge in a gusty wind at one mean speed.
pub struct LinearBuffeting<'a> {
    bridge: &'a Bridge,
    /// A(U), and B as complex (the right-hand side of every frequency's solve).
    a: DMatrix<f64>,
    b: DMatrix<C64>,
    /// Span positions (m) and weights of the Gauss points.
    positions_m: Vec<f64>,
    /// Per component (u, w): the 2N × G matrix of w_g φ_j(x_g) times the load derivatives.
    load_shapes: [DMatrix<f64>; 2],
    /// Output rows over the state: u(l/4) (nondimensional) and θ(l/4).
    outputs: [DVector<f64>; 2],
    speed_m_s: f64,
}

impl<'a> LinearBuffeting<'a> {
    /// The linear system of `bridge` with `array` at `speed_m_s`.
    pub fn new(bridge: &'a Bridge, array: &AbsorberArray, speed_m_s: f64) -> LinearBuffeting<'a> {
        let linear = LinearSystem::new(bridge, array);
        let speed = bridge.scales.speed(speed_m_s);
        let n = bridge.modes_per_field();
        let (x, w) = gauss_legendre(bridge.quadrature_points);
        let [f_u, f_w, m_u, m_w] = bridge.aero.buffeting_derivatives(speed);
        let shape = |f: f64, m: f64| {
            DMatrix::from_fn(2 * n, x.len(), |j, g| {
                let (k, load) = if j < n { (j, f) } else { (j - n, m) };
                w[g] * basis(k + 1, x[g]) * load
            })
        };
        let dim = 2 * linear.coordinates();
        let output = |offset: usize| {
            let mut c = DVector::zeros(dim);
            for k in 0..n {
                c[offset + k] = basis(k + 1, 0.25);
            }
            c
        };
        LinearBuffeting {
            bridge,
            a: linear.matrix(speed),
            b: linear.force_input().map(|v| C64::new(v, 0.0)),
            positions_m: x.iter().map(|x| x * bridge.scales.length_m).collect(),
            load_shapes: [shape(f_u, m_u), shape(f_w, m_w)],
            outputs: [output(0), output(n)],
            speed_m_s,
        }
    }

    /// The rows c H(f) of the outputs (u(l/4), θ(l/4)) per unit generalized force, 2 × 2N.
    fn output_response(&self, f_hz: f64) -> Option<DMatrix<C64>> {
        let omega = self.bridge.scales.omega_hat(f_hz);
        let dim = self.a.nrows();
        let system = DMatrix::from_fn(dim, dim, |i, j| {
            let diagonal = if i == j {
                C64::new(0.0, omega)
            } else {
                C64::new(0.0, 0.0)
            };
            diagonal - C64::new(self.a[(i, j)], 0.0)
        });
        let b = &self.b;
        let h = system.lu().solve(b)?;
        let mut rows = DMatrix::zeros(2, b.ncols());
        for (r, c) in self.outputs.iter().enumerate() {
            for j in 0..b.ncols() {
                let mut s = C64::new(0.0, 0.0);
                for i in 0..dim {
                    if c[i] != 0.0 {
                        s += h[(i, j)] * c[i];
                    }
                }
                rows[(r, j)] = s;
            }
        }
        Some(rows)
    }

    /// Ensemble one-sided PSDs of u(l/4) (m²/Hz) and θ(l/4) (rad²/Hz) at `f_hz` from the
    /// target spectra and coherence of `turbulence`.
    pub fn response_psd(&self, turbulence: &TurbulenceConfig, f_hz: f64) -> Option<[f64; 2]> {
        let rows = self.output_response(f_hz)?;
        let scale = self.bridge.scales.speed(1.0);
        let u = self.speed_m_s;
        let g = self.positions_m.len();
        let width = self.bridge.aero.b * self.bridge.scales.length_m;
        let spec = turbulence.field_spec(u, 1.0, 0, width);
        let mut s_q = DMatrix::<f64>::zeros(rows.ncols(), rows.ncols());
        for (c, (component, shape)) in [
            (Component::Along, &self.load_shapes[0]),
            (Component::Vertical, &self.load_shapes[1]),
        ]
        .into_iter()
        .enumerate()
        {
            let part = if c == 0 { &spec.along } else { &spec.vertical };
            let sigma = part.intensity * u;
            if sigma == 0.0 {
                continue;
            }
            let psd = spec.component_psd(component, f_hz) * scale * scale;
            let coherence = DMatrix::from_fn(g, g, |i, j| {
                davenport_coherence(
                    part.decay,
                    self.positions_m[i] - self.positions_m[j],
                    f_hz,
                    u,
                )
            });
            s_q += shape * coherence * shape.transpose() * psd;
        }
        let length = self.bridge.scales.length_m;
        let mut out = [0.0; 2];
        for (r, o) in out.iter_mut().enumerate() {
            let v = rows.row(r);
            let mut s = C64::new(0.0, 0.0);
            for i in 0..v.ncols() {
                for j in 0..v.ncols() {
                    s += v[i] * v[j].conj() * s_q[(i, j)];
                }
            }
            *o = s.re * if r == 0 { length * length } else { 1.0 };
        }
        Some(out)
    }

    /// The steady-state u(l/4) (m) and θ(l/4) (rad) of the linear system driven by `field`
    /// (generated at this bridge's Gauss points), at the field's samples over one period.
    pub fn steady_response(&self, field: &WindField) -> Option<[Vec<f64>; 2]> {
        let m = field.samples();
        let g = field.points();
        let scale = self.bridge.scales.speed(1.0);
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(m);
        let inverse = planner.plan_fft_inverse(m);
        let bins = m / 2 + 1;
        // Fourier amplitudes A_l = 2X_l/M of u and w per point (x(t) = Σ Re A_l e^{2πi f_l t}).
        let mut amplitudes = [
            DMatrix::<C64>::zeros(g, bins),
            DMatrix::<C64>::zeros(g, bins),
        ];
        let mut input = forward.make_input_vec();
        let mut spectrum = forward.make_output_vec();
        for p in 0..g {
            for (c, amplitude) in amplitudes.iter_mut().enumerate() {
                for (n, x) in input.iter_mut().enumerate() {
                    *x = if c == 0 {
                        field.along(p, n)
                    } else {
                        field.vertical(p, n)
                    } * scale;
                }
                forward.process(&mut input, &mut spectrum).ok()?;
                for (l, v) in spectrum.iter().enumerate() {
                    amplitude[(p, l)] = v * (2.0 / m as f64);
                }
            }
        }
        let df = 1.0 / field.period_s();
        let length = self.bridge.scales.length_m;
        let mut series = [vec![0.0; m], vec![0.0; m]];
        let mut half = [inverse.make_input_vec(), inverse.make_input_vec()];
        let shapes = self
            .load_shapes
            .each_ref()
            .map(|m| m.map(|v| C64::new(v, 0.0)));
        for l in 1..bins - 1 {
            let column = |c: usize| amplitudes[c].column(l).into_owned();
            let (au, aw) = (column(0), column(1));
            if au.iter().chain(aw.iter()).all(|a| a.norm_sqr() == 0.0) {
                continue;
            }
            let q = &shapes[0] * au + &shapes[1] * aw;
            let rows = self.output_response(l as f64 * df)?;
            let response = rows * q;
            for (r, h) in half.iter_mut().enumerate() {
                h[l] = response[r] * 0.5;
            }
        }
        for (r, (h, out)) in half.iter_mut().zip(series.iter_mut()).enumerate() {
            inverse.process(h, out).ok()?;
            if r == 0 {
                out.iter_mut().for_each(|v| *v *= length);
            }
        }
        Some(series)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bare deck's static-force input: B maps a unit Q_v,1 to q̈_1 = 1/m_v only (no device).
    #[test]
    fn force_input_of_the_bare_deck_is_the_inverse_mass() {
        let cfg = crate::BridgeConfig::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../configs/runyang.json"
        )))
        .unwrap();
        let bridge = Bridge::new(&cfg).unwrap();
        let linear = LinearSystem::new(&bridge, &AbsorberArray::empty());
        let b = linear.force_input();
        let n = bridge.modes_per_field();
        let m_v = bridge.galerkin.mass_vertical;
        assert_eq!(b.nrows(), 4 * n);
        assert!((b[(2 * n, 0)] - 1.0 / m_v).abs() < 1e-15);
        assert_eq!(b.column(0).iter().filter(|v| **v != 0.0).count(), 1);
    }
}
