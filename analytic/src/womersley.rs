//! The analytic Womersley solution: fully developed pulsatile flow in a rigid circular pipe,
//! used as the inlet profile and as an exact solution to verify the fluid solver against.
//!
//! # The solution
//!
//! A straight rigid pipe of radius R carries a Newtonian fluid (density ρ, viscosity μ) with
//! axial velocity u(r, t) only, driven by the pressure gradient G(t) = −∂p/∂z:
//!
//! `ρ ∂u/∂t = G(t) + μ (∂²u/∂r² + (1/r) ∂u/∂r)`,  u(R, t) = 0.
//!
//! The flow rate is given as a Fourier series (the convention of
//! [`Waveform::fourier`](pipeline::waveform::Waveform::fourier)):
//!
//! `Q(t) = Re Σ_{k=0}^{n} Q_k e^{i k ω t}`,  ω = 2π/T,  Q_0 real.
//!
//! Everything is linear in Q, so each harmonic has its own profile. The mean is Poiseuille flow,
//!
//! `u_0(r) = 2 Q_0 / (π R²) · (1 − r²/R²)`,  G_0 = 8 μ Q_0 / (π R⁴).
//!
//! Harmonic k ≥ 1 has ω_k = k ω, Womersley number α_k = R √(ω_k ρ/μ) and Λ_k = i^{3/2} α_k
//! (so Λ_k² = −i α_k²). With s = r/R,
//!
//! `u_k(r) = A_k [1 − J0(Λ_k s) / J0(Λ_k)]`,
//!
//! and integrating over the section, `∫_0^R u_k 2πr dr = π R² A_k [1 − 2 J1(Λ_k) / (Λ_k J0(Λ_k))]`,
//! which fixes A_k from Q_k. Substituting into the momentum equation gives the pressure gradient
//! and differentiating at the wall the shear stress:
//!
//! `G_k = i ω_k ρ A_k`,  `τ_k = −μ ∂u_k/∂r (R) = −μ A_k Λ_k J1(Λ_k) / (R J0(Λ_k))`.
//!
//! The wall shear stress is the axial traction of the fluid on the wall, τ = −μ ∂u/∂r at r = R,
//! positive when the flow near the wall goes forward (+z, the direction of positive Q); for
//! Poiseuille flow it is 4 μ Q / (π R³).
//!
//! # Bessel functions
//!
//! The arguments Λ s lie on the ray arg z = 3π/4, where |J0| grows like e^{|z|/√2}; carotid flow
//! (α ≈ 4 at the fundamental, 20–25 harmonics) needs |z| up to ~20, and a test at α = 30 more.
//! The power series is summed for |z| ≤ [`SERIES_LIMIT`], the Hankel asymptotic expansion beyond,
//! and both return J·e^{−|Im z|} so that ratios of large values never overflow. For small α the
//! differences 1 − J0(Λs)/J0(Λ) and 1 − 2J1(Λ)/(ΛJ0(Λ)) are O(α²) and would cancel if formed
//! from the functions; there they are summed term by term from the series instead.

use std::f64::consts::{FRAC_PI_4, PI};

use nalgebra::Complex;

use crate::poiseuille;
use pipeline::signal::TimeSignal;
use pipeline::waveform::Waveform;

type C64 = Complex<f64>;

/// Largest |z| for which the power series is used. At |z| = 17 the series terms reach
/// I0(17) ≈ 2e6 against |J0| ≈ 1.6e4, so at most ~2 digits are lost to cancellation, and the
/// smallest asymptotic term is ≈ e^{−2|z|} ≈ 2e-15: both sides are good to ~1e-14 here.
pub const SERIES_LIMIT: f64 = 17.0;

/// Harmonics kept when a waveform drives a Womersley profile: well past the content of a
/// cardiac waveform (the ICA flow's spectrum is below 1e-3 of its mean past ~25), and the
/// additive flux correction of the boundary profile absorbs the truncation.
const SIGNAL_HARMONICS: usize = 40;

/// Why a Womersley solution could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum WomersleyError {
    #[error("Womersley flow: {0}")]
    Invalid(String),
}

/// `(J0(z), J1(z))` for complex z, to ~1e-14 relative on and near the rays arg z = ±π/4, ±3π/4
/// that Womersley flow needs (and on the imaginary axis).
///
/// Near the real axis the power series cancels more (terms ~e^{|z|} against |J0| ~ e^{|Im z|}),
/// so for 10 < |z| ≤ [`SERIES_LIMIT`] there the result is only good to ~1e-9.
pub fn bessel_j0_j1(z: C64) -> (C64, C64) {
    let (j0, j1) = bessel_j0_j1_scaled(z);
    let grow = z.im.abs().exp();
    (j0 * grow, j1 * grow)
}

/// `(J0(z), J1(z)) · e^{−|Im z|}`: bounded for all z, so ratios are safe for any |z|.
fn bessel_j0_j1_scaled(z: C64) -> (C64, C64) {
    if z.norm() <= SERIES_LIMIT {
        let (j0, j1) = series_j0_j1(z);
        let shrink = (-z.im.abs()).exp();
        (j0 * shrink, j1 * shrink)
    } else {
        asymptotic_j0_j1_scaled(z)
    }
}

/// The power series `J0 = Σ (−z²/4)^m / (m!)²`, `J1 = (z/2) Σ (−z²/4)^m / (m! (m+1)!)`, unscaled.
fn series_j0_j1(z: C64) -> (C64, C64) {
    let q = -z * z * 0.25;
    let (mut t0, mut t1) = (C64::new(1.0, 0.0), C64::new(1.0, 0.0));
    let (mut s0, mut s1) = (t0, t1);
    for m in 1..300 {
        let m = m as f64;
        t0 *= q / (m * m);
        t1 *= q / (m * (m + 1.0));
        s0 += t0;
        s1 += t1;
        // Terms grow until m ≈ |z|/2; stop only once they are decreasing and negligible.
        if m * m > q.norm() && t0.norm() <= 1e-17 * s0.norm() && t1.norm() <= 1e-17 * s1.norm() {
            break;
        }
    }
    (s0, s1 * z * 0.5)
}

/// Hankel's expansion `J_ν(z) = √(2/(πz)) (P_ν cos χ − Q_ν sin χ)`, χ = z − νπ/2 − π/4, with
/// `P_ν = Σ_j (−1)^j a_{2j} / z^{2j}`, `Q_ν = Σ_j (−1)^j a_{2j+1} / z^{2j+1}` and
/// `a_k(ν) = Π_{l=1}^{k} (4ν² − (2l−1)²) / (k! 8^k)`, summed to the smallest term. Scaled by
/// e^{−|Im z|}.
fn asymptotic_j0_j1_scaled(z: C64) -> (C64, C64) {
    // The expansion is uniform in the right half-plane; reflect there.
    let (w, flip) = if z.re < 0.0 { (-z, true) } else { (z, false) };
    let (p0, q0) = hankel_pq(0.0, w);
    let (p1, q1) = hankel_pq(1.0, w);
    let y = w.im.abs();
    let i = C64::new(0.0, 1.0);
    // cos χ and sin χ times e^{−|Im w|}, from e^{±iχ − |Im w|}: one factor has modulus 1, the
    // other e^{−2|Im w|}, so nothing overflows.
    let trig = |chi: C64| {
        let plus = (i * chi - y).exp();
        let minus = (-i * chi - y).exp();
        ((plus + minus) * 0.5, (plus - minus) / (2.0 * i))
    };
    let amp = (2.0 / (PI * w)).sqrt();
    let (c0, s0) = trig(w - FRAC_PI_4);
    let (c1, s1) = trig(w - 3.0 * FRAC_PI_4);
    let j0 = amp * (p0 * c0 - q0 * s0);
    let j1 = amp * (p1 * c1 - q1 * s1);
    if flip {
        (j0, -j1)
    } else {
        (j0, j1)
    }
}

fn hankel_pq(nu: f64, z: C64) -> (C64, C64) {
    let mu = 4.0 * nu * nu;
    let (mut p, mut q) = (C64::new(1.0, 0.0), C64::new(0.0, 0.0));
    let mut term = C64::new(1.0, 0.0); // a_k / z^k, signs of P and Q folded in below
    let mut previous = f64::INFINITY;
    for k in 1..200 {
        let kf = k as f64;
        let odd = 2.0 * kf - 1.0;
        term *= (mu - odd * odd) / (kf * 8.0) / z;
        let size = term.norm();
        // An asymptotic series: stop at its smallest term, before it diverges.
        if size >= previous {
            break;
        }
        previous = size;
        // k = 1, 2, 3, 4, ... contributes +Q, −P, −Q, +P, ...
        match k % 4 {
            1 => q += term,
            2 => p -= term,
            3 => q -= term,
            _ => p += term,
        }
        if size <= 1e-17 {
            break;
        }
    }
    (p, q)
}

/// The shape functions of one harmonic, all finite for any α and accurate as α → 0.
#[derive(Clone, Copy, Debug)]
struct Shape {
    lambda: C64,
    /// J0(Λ) e^{−|Im Λ|}.
    j0_scaled: C64,
}

impl Shape {
    fn new(alpha: f64) -> Self {
        let lambda = C64::from_polar(alpha, 3.0 * FRAC_PI_4);
        Self {
            lambda,
            j0_scaled: bessel_j0_j1_scaled(lambda).0,
        }
    }

    fn small(&self) -> bool {
        self.lambda.norm() <= SERIES_LIMIT
    }

    /// `1 − J0(Λ s) / J0(Λ)`.
    fn profile(&self, s: f64) -> C64 {
        if self.small() {
            // Σ_{m≥1} t_m (1 − s^{2m}) / J0(Λ): the leading 1 cancels exactly.
            let q = -self.lambda * self.lambda * 0.25;
            let (s2, mut s2m) = (s * s, 1.0);
            let mut t = C64::new(1.0, 0.0);
            let (mut sum, mut j0) = (C64::new(0.0, 0.0), C64::new(1.0, 0.0));
            for m in 1..300 {
                let mf = m as f64;
                t *= q / (mf * mf);
                s2m *= s2;
                sum += t * (1.0 - s2m);
                j0 += t;
                if mf * mf > q.norm() && t.norm() <= 1e-17 * j0.norm() {
                    break;
                }
            }
            sum / j0
        } else {
            let z = self.lambda * s;
            let (j0s, _) = bessel_j0_j1_scaled(z);
            let relative_growth = (z.im.abs() - self.lambda.im.abs()).exp();
            1.0 - j0s / self.j0_scaled * relative_growth
        }
    }

    /// `1 − 2 J1(Λ) / (Λ J0(Λ))`: the section mean of `profile`.
    fn flow(&self) -> C64 {
        if self.small() {
            // J0 − 2 J1/Λ = Σ_{m≥1} t_m · m/(m+1).
            let q = -self.lambda * self.lambda * 0.25;
            let mut t = C64::new(1.0, 0.0);
            let (mut sum, mut j0) = (C64::new(0.0, 0.0), C64::new(1.0, 0.0));
            for m in 1..300 {
                let mf = m as f64;
                t *= q / (mf * mf);
                sum += t * (mf / (mf + 1.0));
                j0 += t;
                if mf * mf > q.norm() && t.norm() <= 1e-17 * j0.norm() {
                    break;
                }
            }
            sum / j0
        } else {
            let (j0s, j1s) = bessel_j0_j1_scaled(self.lambda);
            1.0 - 2.0 * j1s / (self.lambda * j0s)
        }
    }

    /// `Λ J1(Λ) / J0(Λ)` = −R ∂profile/∂r at the wall.
    fn wall(&self) -> C64 {
        let (j0s, j1s) = bessel_j0_j1_scaled(self.lambda);
        self.lambda * j1s / j0s
    }
}

/// One harmonic k ≥ 1 of the solution, its complex amplitudes ready to multiply by e^{ikωt}.
#[derive(Clone, Debug)]
struct Mode {
    k: f64,
    shape: Shape,
    flow: C64,
    /// A_k: u_k(r) = A_k · profile(r/R).
    amplitude: C64,
    pressure_gradient: C64,
    wall_shear_stress: C64,
}

/// Womersley flow in a rigid pipe for a given periodic flow rate (see the module docs).
#[derive(Clone, Debug)]
pub struct Womersley {
    radius: f64,
    density: f64,
    viscosity: f64,
    omega: f64,
    mean_flow: f64,
    modes: Vec<Mode>,
}

impl Womersley {
    /// The solution for `Q(t) = Re Σ_k flow[k] e^{i k ω t}`, ω = 2π/period, in SI units:
    /// radius \[m\], density \[kg/m³\], viscosity \[Pa s\], period \[s\], flow \[m³/s\]. The imaginary
    /// part of `flow[0]` is ignored (a mean is real).
    pub fn new(
        radius: f64,
        density: f64,
        viscosity: f64,
        period: f64,
        flow: &[C64],
    ) -> Result<Self, WomersleyError> {
        for (name, value) in [
            ("radius", radius),
            ("density", density),
            ("viscosity", viscosity),
            ("period", period),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(WomersleyError::Invalid(format!(
                    "{name} must be a positive number, not {value}"
                )));
            }
        }
        if flow.is_empty() {
            return Err(WomersleyError::Invalid(
                "no flow-rate coefficients (need at least the mean)".into(),
            ));
        }
        if let Some(k) = flow
            .iter()
            .position(|c| !(c.re.is_finite() && c.im.is_finite()))
        {
            return Err(WomersleyError::Invalid(format!(
                "flow-rate coefficient {k} is not finite: {}",
                flow[k]
            )));
        }
        let omega = 2.0 * PI / period;
        let area = PI * radius * radius;
        let modes = flow
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, &q)| {
                let k = k as f64;
                let omega_k = k * omega;
                let shape = Shape::new(radius * (omega_k * density / viscosity).sqrt());
                let amplitude = q / (area * shape.flow());
                Mode {
                    k,
                    shape,
                    flow: q,
                    amplitude,
                    pressure_gradient: C64::new(0.0, omega_k * density) * amplitude,
                    wall_shear_stress: -viscosity * amplitude * shape.wall() / radius,
                }
            })
            .collect();
        Ok(Self {
            radius,
            density,
            viscosity,
            omega,
            mean_flow: flow[0].re,
            modes,
        })
    }

    /// The solution for a flow-rate waveform already in m³/s (e.g. a normalised waveform
    /// `.scaled(mean_flow)`), truncated to its mean and first `n_harmonics` harmonics.
    pub fn from_waveform(
        waveform: &Waveform,
        n_harmonics: usize,
        radius: f64,
        density: f64,
        viscosity: f64,
    ) -> Result<Self, WomersleyError> {
        Self::new(
            radius,
            density,
            viscosity,
            waveform.period(),
            &waveform.fourier(n_harmonics),
        )
    }

    /// The solution in a pipe of `radius` whose flow rate is the case signal `flow`: a
    /// constant Q is the mean alone (period 1 s); a waveform s(t) = scale × w(t) + offset has
    /// the coefficients scale × w_k, plus the offset in the mean, up to
    /// min(40, n/2 − 1) harmonics of its n samples.
    pub fn of_signal(
        flow: &TimeSignal,
        radius: f64,
        density: f64,
        viscosity: f64,
    ) -> Result<Self, WomersleyError> {
        let (period, coefficients) = match flow {
            TimeSignal::Constant(q) => (1.0, vec![Complex::new(*q, 0.0)]),
            TimeSignal::Waveform {
                waveform,
                scale,
                offset,
            } => {
                let n = SIGNAL_HARMONICS.min(waveform.values().len() / 2 - 1);
                let mut c: Vec<Complex<f64>> =
                    waveform.fourier(n).iter().map(|c| c * *scale).collect();
                c[0] += offset;
                (waveform.period(), c)
            }
        };
        Self::new(radius, density, viscosity, period, &coefficients)
    }

    /// The Womersley number of the fundamental, α = R √(ωρ/μ) (real).
    pub fn womersley_number(&self) -> f64 {
        self.radius * (self.omega * self.density / self.viscosity).sqrt()
    }

    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The period T = 2π/ω \[s\].
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    /// The number of harmonics above the mean.
    pub fn harmonics(&self) -> usize {
        self.modes.len()
    }

    /// The Stokes layer of harmonic k ≥ 1, δ_k = √(2μ/(ρ k ω)) = √2 R/α_k \[m\]: the depth
    /// over which its profile departs from plug flow at the wall.
    pub fn stokes_layer(&self, k: usize) -> f64 {
        (2.0 * self.viscosity / (self.density * k as f64 * self.omega)).sqrt()
    }

    /// The highest harmonic whose wall shear stress amplitude |τ_k| is at least `fraction` of
    /// the history's peak max_t |τ(t)| (sampled at 64 points a period of the highest
    /// harmonic), or None if none is: the harmonic whose Stokes layer a mesh must resolve for
    /// the wall shear stress to within that fraction.
    pub fn highest_significant_harmonic(&self, fraction: f64) -> Option<usize> {
        let samples = 64 * self.modes.len().max(1);
        let period = self.period();
        let peak = (0..samples)
            .map(|i| {
                self.wall_shear_stress(period * i as f64 / samples as f64)
                    .abs()
            })
            .fold(0.0f64, f64::max);
        self.modes
            .iter()
            .rposition(|m| m.wall_shear_stress.norm() >= fraction * peak)
            .map(|i| i + 1)
    }

    /// Re Σ_{k≥1} c_k e^{ikωt} for the harmonic amplitudes chosen by `pick`, plus `mean`.
    fn sum(&self, t: f64, mean: f64, pick: impl Fn(&Mode) -> C64) -> f64 {
        mean + self
            .modes
            .iter()
            .map(|m| (pick(m) * C64::from_polar(1.0, m.k * self.omega * t)).re)
            .sum::<f64>()
    }

    /// The flow rate Q(t) \[m³/s\] the solution carries.
    pub fn flow_rate(&self, t: f64) -> f64 {
        self.sum(t, self.mean_flow, |m| m.flow)
    }

    /// The axial velocity u(r, t) \[m/s\] at distance `r` from the axis, 0 ≤ r ≤ R. (Outside the
    /// pipe the formula continues analytically; it is not a flow there.)
    pub fn velocity(&self, r: f64, t: f64) -> f64 {
        let s = r.abs() / self.radius;
        let poiseuille = 2.0 * self.mean_flow / (PI * self.radius * self.radius) * (1.0 - s * s);
        self.sum(t, poiseuille, |m| m.amplitude * m.shape.profile(s))
    }

    /// u(0, t) \[m/s\].
    pub fn centreline_velocity(&self, t: f64) -> f64 {
        self.velocity(0.0, t)
    }

    /// τ(t) = −μ ∂u/∂r at r = R \[Pa\]: positive when the flow at the wall goes forward.
    pub fn wall_shear_stress(&self, t: f64) -> f64 {
        let poiseuille = poiseuille::wall_shear_stress(self.viscosity, self.mean_flow, self.radius);
        self.sum(t, poiseuille, |m| m.wall_shear_stress)
    }

    /// G(t) = −∂p/∂z \[Pa/m\], positive when it pushes fluid forward.
    pub fn pressure_gradient(&self, t: f64) -> f64 {
        // The drop over a unit length: 8μ × 1 is 8μ exactly.
        let poiseuille =
            poiseuille::pressure_drop(self.viscosity, 1.0, self.mean_flow, self.radius);
        self.sum(t, poiseuille, |m| m.pressure_gradient)
    }
}

#[cfg(test)]
// Reference values are pasted as mpmath printed them.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    fn ica() -> Waveform {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../cases/waveforms/ica_flow_normalized.txt"
        );
        Waveform::read(path).unwrap()
    }

    fn rel(a: C64, b: C64) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// ber/bei and J1 on the ray i^{3/2} x, from mpmath (30 digits).
    #[test]
    fn bessel_matches_kelvin_function_values() {
        #[rustfmt::skip]
        let table: [(f64, [f64; 4]); 6] = [
            (1.0, [0.98438178121308688, 0.24956604003665972, -0.39586826101971139, 0.30755663137553655]),
            (5.0, [-6.2300824786663577, 0.11603438155020038, 0.3597766667766728, -5.7979079017926252]),
            (10.0, [138.84046594163265, 56.370458553906638, -59.477610426263329, 131.87863917568693]),
            (16.0, [-659.49690435853242, -8190.7100202055956, 8024.8314836705164, -459.77618096639575]),
            (20.0, [47489.37026506176, 114775.19736006622, -113602.51898665045, 44584.37470400382]),
            (35.0, [2693630831.116727, -2660873055.3930861, 2606509847.4451125, 2693582832.818528]),
        ];
        let mut worst: f64 = 0.0;
        for (x, [ber, bei, j1re, j1im]) in table {
            let (j0, j1) = bessel_j0_j1(C64::from_polar(x, 3.0 * FRAC_PI_4));
            let (e0, e1) = (rel(j0, C64::new(ber, bei)), rel(j1, C64::new(j1re, j1im)));
            println!("x = {x:>4}: J0 rel. error {e0:.1e}, J1 {e1:.1e}");
            worst = worst.max(e0).max(e1);
        }
        assert!(worst < 1e-13, "worst relative error {worst:e}");
    }

    /// On the rays used; on the real axis they differ by 6e-10 (the series' cancellation, see
    /// [`bessel_j0_j1`]).
    #[test]
    fn series_and_asymptotic_agree_at_the_switch() {
        let mut worst: f64 = 0.0;
        for angle in [
            3.0 * FRAC_PI_4,
            FRAC_PI_4,
            -FRAC_PI_4,
            -3.0 * FRAC_PI_4,
            0.5 * PI,
        ] {
            let z = C64::from_polar(SERIES_LIMIT, angle);
            let (s0, s1) = series_j0_j1(z);
            let shrink = (-z.im.abs()).exp();
            let (a0, a1) = asymptotic_j0_j1_scaled(z);
            let e = rel(s0 * shrink, a0).max(rel(s1 * shrink, a1));
            println!("arg z = {angle:.3}: {e:.1e}");
            worst = worst.max(e);
        }
        println!("series vs asymptotic at |z| = {SERIES_LIMIT}: {worst:.1e}");
        assert!(worst < 1e-10, "{worst:e}");
    }

    /// The shape functions against mpmath (40 digits), across both branches and small α.
    #[test]
    fn shapes_match_reference_values() {
        #[rustfmt::skip]
        let profile = [
            (0.01, 0.5, 3.2226562490403652e-10, 1.8749999994445801e-5),
            (4.0, 0.5, 0.97445318944380014, 0.35644643839930524),
            (20.0, 0.9, 0.96015134420415218, 0.25327719210033804),
            (35.0, 0.5, 0.99999411619376309, -1.1274003970051662e-6),
            (35.0, 0.99, 0.23920115157482233, 0.19225041308159463),
        ];
        #[rustfmt::skip]
        let flow = [
            (0.01, 2.0833333327148438e-10, 1.2499999996419271e-5),
            (4.0, 0.64296103023169412, 0.29208955075399027),
            (20.0, 0.92926557741640993, 0.068188681159395582),
        ];
        #[rustfmt::skip]
        let wall = [
            (4.0, -2.3367164060319222, -2.856311758146447),
            (20.0, -13.637736231879116, -14.146884516718014),
            (35.0, -24.246215465996832, -24.751367968874577),
        ];
        let mut worst: f64 = 0.0;
        for (alpha, s, re, im) in profile {
            worst = worst.max(rel(Shape::new(alpha).profile(s), C64::new(re, im)));
        }
        for (alpha, re, im) in flow {
            worst = worst.max(rel(Shape::new(alpha).flow(), C64::new(re, im)));
        }
        for (alpha, re, im) in wall {
            worst = worst.max(rel(Shape::new(alpha).wall(), C64::new(re, im)));
        }
        println!("shape functions: worst relative error {worst:.1e}");
        assert!(worst < 1e-12, "{worst:e}");
    }

    const RHO: f64 = 1050.0;
    const MU: f64 = 3.5e-3;
    /// ICA mean flow, ≈ 270 ml/min.
    const MEAN_FLOW: f64 = 4.5e-6;

    /// The radius that gives Womersley number `alpha` at `period`.
    fn radius_for(alpha: f64, period: f64) -> f64 {
        alpha / (2.0 * PI / period * RHO / MU).sqrt()
    }

    fn ica_flow(alpha: f64, harmonics: usize) -> Womersley {
        let w = ica().scaled(MEAN_FLOW);
        let r = radius_for(alpha, w.period());
        Womersley::from_waveform(&w, harmonics, r, RHO, MU).unwrap()
    }

    /// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from the Chebyshev guess).
    fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                loop {
                    let (mut p0, mut p1) = (1.0, x);
                    for j in 2..=n {
                        let j = j as f64;
                        (p0, p1) = (p1, ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j);
                    }
                    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-15 {
                        let (mut p0, mut p1) = (1.0, x);
                        for j in 2..=n {
                            let j = j as f64;
                            (p0, p1) = (p1, ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j);
                        }
                        let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                        return (x, 2.0 / ((1.0 - x * x) * dp * dp));
                    }
                }
            })
            .collect()
    }

    #[test]
    fn carotid_womersley_number() {
        let w = ica().scaled(MEAN_FLOW);
        let flow = Womersley::from_waveform(&w, 20, 3e-3, RHO, MU).unwrap();
        let expected = 3e-3 * (2.0 * PI / 0.951 * RHO / MU).sqrt();
        assert!((flow.womersley_number() - expected).abs() < 1e-12);
        assert!((flow.womersley_number() - 4.2236).abs() < 1e-3);
        assert_eq!(flow.harmonics(), 20);
        assert!(Womersley::new(-1.0, RHO, MU, 1.0, &[C64::new(1.0, 0.0)]).is_err());
        assert!(Womersley::new(1.0, RHO, MU, 1.0, &[]).is_err());
    }

    /// (a) As α → 0 every harmonic is quasi-steady Poiseuille flow for its instantaneous Q.
    #[test]
    fn small_alpha_is_poiseuille_for_each_harmonic() {
        let radius = 3e-3;
        // Fundamental α = 1e-4, so α_k² ≤ 2.5e-7 for k ≤ 5.
        let period = 2.0 * PI * RHO * radius * radius / (MU * 1e-8);
        let area = PI * radius * radius;
        let (mut worst_u, mut worst_tau, mut worst_g): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for k in 1..=5 {
            let mut flow = vec![C64::new(0.0, 0.0); k + 1];
            flow[k] = C64::from_polar(1e-6, 0.7);
            let w = Womersley::new(radius, RHO, MU, period, &flow).unwrap();
            let amplitude = flow[k].norm();
            for i in 0..7 {
                let t = period * i as f64 / 7.0;
                let q = w.flow_rate(t);
                for s in [0.0, 0.3, 0.7, 0.95, 1.0] {
                    let u = w.velocity(s * radius, t);
                    let exact = 2.0 * q / area * (1.0 - s * s);
                    worst_u = worst_u.max((u - exact).abs() / (2.0 * amplitude / area));
                }
                let tau_scale = 4.0 * MU * amplitude / (PI * radius.powi(3));
                let tau = w.wall_shear_stress(t);
                worst_tau = worst_tau.max((tau - tau_scale * q / amplitude).abs() / tau_scale);
                let g_scale = 8.0 * MU * amplitude / (PI * radius.powi(4));
                let g = w.pressure_gradient(t);
                worst_g = worst_g.max((g - g_scale * q / amplitude).abs() / g_scale);
            }
        }
        println!(
            "α = 1e-4..5e-4 vs Poiseuille: velocity {worst_u:.1e}, WSS {worst_tau:.1e}, \
             G {worst_g:.1e} (relative to the harmonic's amplitude)"
        );
        assert!(worst_u < 1e-6 && worst_tau < 1e-6 && worst_g < 1e-6);
    }

    /// (b) The velocity profile carries the flow rate it was built from.
    #[test]
    fn profile_integrates_to_the_flow_rate() {
        // 16 panels of 16-point Gauss–Legendre on [0, R]: the wall layer at α_k = 50 is
        // ~R/35 thick, several nodes per layer thickness in the last panel.
        let rule = gauss_legendre(16);
        let panels = 16;
        let waveform = ica().scaled(MEAN_FLOW);
        for (alpha, harmonics) in [(4.0, 10), (4.0, 25), (10.0, 10), (10.0, 25)] {
            let w = ica_flow(alpha, harmonics);
            let radius = w.radius();
            let h = radius / panels as f64;
            let mut worst: f64 = 0.0;
            // Sample times (≈ 0, 0.05, 0.109, 0.3, 0.6, 0.9 s), where `waveform.value` is exact.
            for j in [0, 53, 114, 315, 630, 946] {
                let t = waveform.times()[j];
                let mut integral = 0.0;
                for p in 0..panels {
                    for &(x, weight) in &rule {
                        let r = h * (p as f64 + 0.5 * (x + 1.0));
                        integral += 0.5 * h * weight * w.velocity(r, t) * 2.0 * PI * r;
                    }
                }
                worst = worst.max((integral - w.flow_rate(t)).abs() / w.flow_rate(t).abs());
                if harmonics >= 20 {
                    // The series is the file's own: the truncation costs nothing.
                    let d = (w.flow_rate(t) - waveform.value(t)).abs() / waveform.value(t);
                    assert!(d < 1e-12, "Q(t = {t}) vs the waveform: {d:e}");
                }
            }
            println!("α = {alpha}, {harmonics} harmonics: |∫u dA − Q| / Q ≤ {worst:.1e}");
            assert!(worst < 1e-9, "{worst:e}");
        }
    }

    /// (c) At high α a harmonic's core moves as a plug; only a wall layer ~R√2/α feels μ.
    #[test]
    fn high_alpha_core_is_flat() {
        let period = 1.0;
        let flow = [C64::new(0.0, 0.0), C64::new(1e-6, 0.0)];
        let deviation = |alpha: f64| {
            let w = Womersley::new(radius_for(alpha, period), RHO, MU, period, &flow).unwrap();
            let r = w.radius();
            let (mut core, mut layer, mut scale): (f64, f64, f64) = (0.0, 0.0, 0.0);
            for i in 0..16 {
                let t = period * i as f64 / 16.0;
                let u0 = w.centreline_velocity(t);
                core = core.max((w.velocity(0.5 * r, t) - u0).abs());
                layer = layer.max((w.velocity(0.97 * r, t) - u0).abs());
                scale = scale.max(u0.abs());
            }
            (core / scale, layer / scale)
        };
        let (core30, layer30) = deviation(30.0);
        let (core3, _) = deviation(3.0);
        println!(
            "max|u(0.5R) − u(0)| / max|u(0)|: α = 30 {core30:.1e}, α = 3 {core3:.2}; \
             α = 30 at 0.97R: {layer30:.2}"
        );
        // Expected |J0(Λ/2)/J0(Λ)| ≈ √2 e^{−α/(2√2)} ≈ 3.5e-5 at α = 30.
        assert!(core30 < 1e-4, "{core30:e}");
        assert!(layer30 > 0.1, "the wall layer is not flat: {layer30}");
        assert!(core3 > 0.1, "at α = 3 the core is not flat: {core3}");
        // Unscaled, J0(Λ) would overflow beyond α ≈ 1000; the scaled ratios must not.
        let (core, _) = deviation(5000.0);
        assert!(core.is_finite() && core < 1e-12, "α = 5000: {core:e}");
    }

    /// (d) ρ ∂u/∂t = G + μ (u'' + u'/r), checked with fourth-order central differences.
    #[test]
    fn momentum_balance_by_finite_differences() {
        let d1 = |f: &dyn Fn(f64) -> f64, x: f64, h: f64| {
            (f(x - 2.0 * h) - 8.0 * f(x - h) + 8.0 * f(x + h) - f(x + 2.0 * h)) / (12.0 * h)
        };
        let d2 = |f: &dyn Fn(f64) -> f64, x: f64, h: f64| {
            (-f(x - 2.0 * h) + 16.0 * f(x - h) - 30.0 * f(x) + 16.0 * f(x + h) - f(x + 2.0 * h))
                / (12.0 * h * h)
        };
        for (alpha, harmonics) in [(4.0, 20), (10.0, 20)] {
            let w = ica_flow(alpha, harmonics);
            let (radius, period) = (w.radius(), w.period());
            let (hr, ht) = (1e-3 * radius, 1e-4 * period);
            let mut worst: f64 = 0.0;
            for s in [0.2, 0.6, 0.9, 0.98] {
                let r = s * radius;
                for t in [0.05, 0.109, 0.4, 0.8] {
                    let in_r = |x: f64| w.velocity(x, t);
                    let in_t = |x: f64| w.velocity(r, x);
                    let inertia = RHO * d1(&in_t, t, ht);
                    let viscous = MU * (d2(&in_r, r, hr) + d1(&in_r, r, hr) / r);
                    let g = w.pressure_gradient(t);
                    let scale = inertia.abs() + viscous.abs() + g.abs();
                    worst = worst.max((inertia - g - viscous).abs() / scale);
                }
            }
            println!("α = {alpha}: momentum residual / (|ρu_t| + |G| + |μ∇²u|) ≤ {worst:.1e}");
            assert!(worst < 1e-6, "{worst:e}");
        }
    }

    /// (e) The closed-form wall shear stress is −μ ∂u/∂r of `velocity` at the wall.
    #[test]
    fn wall_shear_stress_is_the_velocity_gradient_at_the_wall() {
        for (alpha, harmonics) in [(4.0, 20), (10.0, 20)] {
            let w = ica_flow(alpha, harmonics);
            let radius = w.radius();
            let h = 1e-3 * radius;
            let mut worst: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for i in 0..40 {
                let t = w.period() * i as f64 / 40.0;
                let u = |j: f64| w.velocity(radius - j * h, t);
                // Fourth-order one-sided difference from inside the pipe.
                let dudr = (25.0 * u(0.0) - 48.0 * u(1.0) + 36.0 * u(2.0) - 16.0 * u(3.0)
                    + 3.0 * u(4.0))
                    / (12.0 * h);
                let tau = w.wall_shear_stress(t);
                worst = worst.max((tau + MU * dudr).abs());
                scale = scale.max(tau.abs());
                assert!(u(0.0).abs() < 1e-15 * w.centreline_velocity(t).abs().max(1e-3));
            }
            println!(
                "α = {alpha}: |τ + μ ∂u/∂r| / max|τ| ≤ {:.1e}",
                worst / scale
            );
            assert!(worst / scale < 1e-6);
            // Forward flow at peak systole drags the wall forward.
            assert!(w.wall_shear_stress(0.109) > 0.0);
        }
    }

    /// The Stokes layer is √2 R/α_k; the significant harmonics are those the wall shear
    /// stress history carries above the asked fraction of its peak.
    #[test]
    fn stokes_layers_and_the_significant_harmonics() {
        let radius = 4e-3;
        let mut flow = vec![C64::new(1e-6, 0.0); 4];
        flow[1] = C64::from_polar(6e-7, 0.3);
        flow[2] = C64::new(0.0, 0.0);
        flow[3] = C64::from_polar(1e-10, 1.1);
        let w = Womersley::new(radius, RHO, MU, 0.951, &flow).unwrap();
        for k in 1..=3 {
            let alpha_k = w.womersley_number() * (k as f64).sqrt();
            let want = 2f64.sqrt() * radius / alpha_k;
            assert!((w.stokes_layer(k) - want).abs() < 1e-14 * want);
        }
        // |τ_3| is about 1e-4 of the first harmonic's (at most √3 α/α of its flow ratio).
        assert_eq!(w.highest_significant_harmonic(1e-2), Some(1));
        assert_eq!(w.highest_significant_harmonic(1e-7), Some(3));
        assert_eq!(
            Womersley::new(radius, RHO, MU, 0.951, &flow[..1])
                .unwrap()
                .highest_significant_harmonic(1e-2),
            None
        );
        // The carotid case's inflow: the ICA waveform, cycle mean 3.49e-6 m³/s, R = 4 mm, its
        // blood's ρ = 1410 kg/m³ and μ = 2.9e-3 Pa·s.
        let ica =
            Womersley::from_waveform(&ica().scaled(3.489e-6), 40, radius, 1410.0, 2.9e-3).unwrap();
        let n = ica.highest_significant_harmonic(1e-2).unwrap();
        println!(
            "ICA flow at α = {:.2}: harmonics to {n} carry ≥ 1% of the WSS peak, δ_{n} = {:.3} mm",
            ica.womersley_number(),
            1e3 * ica.stokes_layer(n)
        );
        assert!((5..=40).contains(&n), "{n}");
    }
}
