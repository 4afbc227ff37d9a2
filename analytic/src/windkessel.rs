//! The three-element Windkessel (RCR) in the frequency domain: its impedance
//! Z(ω) = R_p + R_d/(1 + iωR_dC), the periodic pressure at the root of outlets in parallel
//! under a periodic inflow, p(t) = P_d + Re Σ_k Z_∥(kω) Q̂_k e^{ikωt}, and the tuning of such a
//! set to a diastolic and a systolic pressure (docs/windkessel.md), and a case's outlets so
//! tuned ([`case_outlets`]).

use nalgebra::Complex;
use pipeline::case::{Case, Windkessel, WindkesselRule, WindkesselTune};
use pipeline::signal::TimeSignal;
use std::f64::consts::PI;
use std::path::Path;

/// One RCR: R_p, R_d [Pa·s/m³] and C [m³/Pa].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rcr {
    pub proximal: f64,
    pub capacitance: f64,
    pub distal: f64,
}

impl Rcr {
    /// Z(ω) = R_p + R_d/(1 + iωR_dC).
    pub fn impedance(&self, omega: f64) -> Complex<f64> {
        Complex::new(self.proximal, 0.0)
            + Complex::new(self.distal, 0.0)
                / Complex::new(1.0, omega * self.distal * self.capacitance)
    }
}

/// Z_∥ = 1/Σ 1/Z_j of outlets in parallel (the vessel between them taken as lossless).
pub fn parallel(outlets: &[Rcr], omega: f64) -> Complex<f64> {
    Complex::new(1.0, 0.0)
        / outlets
            .iter()
            .map(|o| Complex::new(1.0, 0.0) / o.impedance(omega))
            .sum::<Complex<f64>>()
}

/// The periodic pressure above P_d at time `t` under the inflow Re Σ_k q_k e^{ikωt}
/// (`flow`: the mean and harmonics, as `pipeline::waveform::Waveform::fourier` gives them).
pub fn periodic_pressure(outlets: &[Rcr], flow: &[Complex<f64>], period: f64, t: f64) -> f64 {
    let omega = 2.0 * PI / period;
    flow.iter()
        .enumerate()
        .map(|(k, q)| {
            let kw = k as f64 * omega;
            (parallel(outlets, kw) * q * Complex::from_polar(1.0, kw * t)).re
        })
        .sum()
}

/// The periodic pressure of outlet `j`'s capacitor above P_d at `t`: P_c = p − R_p Q_j,
/// Q_j = p/Z_j, harmonic by harmonic.
pub fn capacitor_pressure(
    outlets: &[Rcr],
    j: usize,
    flow: &[Complex<f64>],
    period: f64,
    t: f64,
) -> f64 {
    let omega = 2.0 * PI / period;
    let o = &outlets[j];
    flow.iter()
        .enumerate()
        .map(|(k, q)| {
            let kw = k as f64 * omega;
            let p = parallel(outlets, kw) * q;
            let pc = p - p * o.proximal / o.impedance(kw);
            (pc * Complex::from_polar(1.0, kw * t)).re
        })
        .sum()
}

/// The smallest and largest pressure above P_d over a period, sampled at `n` instants.
pub fn pressure_range(outlets: &[Rcr], flow: &[Complex<f64>], period: f64, n: usize) -> (f64, f64) {
    Samples::new(flow.len(), n).range(outlets, flow, period)
}

/// e^{ikωt_i} at `n` instants of a period, for harmonics 0 ..= k_max: the tuning evaluates
/// the pressure at the same instants for thousands of outlet sets.
struct Samples {
    phases: Vec<Complex<f64>>,
    harmonics: usize,
}

impl Samples {
    fn new(harmonics: usize, n: usize) -> Samples {
        let phases = (0..n)
            .flat_map(|i| {
                (0..harmonics)
                    .map(move |k| Complex::from_polar(1.0, 2.0 * PI * (k * i) as f64 / n as f64))
            })
            .collect();
        Samples { phases, harmonics }
    }

    /// [`pressure_range`] with Z_∥ q_k formed once per harmonic.
    fn range(&self, outlets: &[Rcr], flow: &[Complex<f64>], period: f64) -> (f64, f64) {
        let omega = 2.0 * PI / period;
        let zq: Vec<Complex<f64>> = flow
            .iter()
            .enumerate()
            .map(|(k, q)| parallel(outlets, k as f64 * omega) * q)
            .collect();
        self.phases
            .chunks(self.harmonics)
            .map(|e| zq.iter().zip(e).map(|(a, b)| (a * b).re).sum::<f64>())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p), hi.max(p))
            })
    }
}

/// Outlets tuned to a diastolic and a systolic pressure above P_d: outlet j keeps its
/// proximal resistance `proximal[j]` (the branch's characteristic impedance), takes a total
/// resistance R_p + R_d = P̄/Q̄_j so that the mean flows split as `mean_flows` (P̄ the mean
/// pressure), and every outlet has the same time constant τ = R_dC. P̄ and τ are set so the
/// pressure's minimum is `diastolic` and its range `pulse` (bisection in each; the pulse falls
/// as τ grows, the minimum rises with P̄).
pub fn tune(
    flow: &[Complex<f64>],
    period: f64,
    mean_flows: &[f64],
    proximal: &[f64],
    diastolic: f64,
    pulse: f64,
) -> Vec<Rcr> {
    let outlets = |mean: f64, tau: f64| -> Vec<Rcr> {
        mean_flows
            .iter()
            .zip(proximal)
            .map(|(&q, &r_p)| {
                let distal = mean / q - r_p;
                Rcr {
                    proximal: r_p,
                    capacitance: tau / distal,
                    distal,
                }
            })
            .collect()
    };
    let samples = Samples::new(flow.len(), 2000);
    let bisect = |mut lo: f64, mut hi: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if mid == lo || mid == hi {
                break;
            }
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    // The mean pressure whose minimum is `diastolic` at a given τ.
    let mean_for = |tau: f64| -> f64 {
        bisect(diastolic, diastolic + 10.0 * pulse, &|mean| {
            samples.range(&outlets(mean, tau), flow, period).0 - diastolic
        })
    };
    let tau = bisect(1e-4 * period, 1e2 * period, &|tau| {
        let (lo, hi) = samples.range(&outlets(mean_for(tau), tau), flow, period);
        pulse - (hi - lo)
    });
    outlets(mean_for(tau), tau)
}

/// The inlet's flow waveform of simulation `sim_name` as its mean and harmonics (read
/// relative to `case_dir`), and its period.
pub fn inflow(
    case: &Case,
    sim_name: &str,
    case_dir: &Path,
) -> Result<(Vec<Complex<f64>>, f64), String> {
    let sim = &case.simulation[sim_name];
    let field = format!("simulation.{sim_name}.boundary.inlet.velocity.flow");
    let inflow = sim
        .boundary
        .get("inlet")
        .and_then(|bc| bc.velocity.as_ref())
        .ok_or(format!("{field}: the 0D model needs the inlet's flow"))?;
    let TimeSignal::Waveform {
        waveform,
        scale,
        offset,
    } = TimeSignal::new(&inflow.flow, case_dir, &field)?
    else {
        return Err(format!("{field}: the 0D model needs a flow waveform"));
    };
    let mut flow: Vec<Complex<f64>> = waveform
        .fourier(HARMONICS)
        .iter()
        .map(|c| c * scale)
        .collect();
    flow[0] += offset;
    Ok((flow, waveform.period()))
}

/// The periodic state at `t` of outlets in parallel whose common root also holds the
/// artery's compliance C_a (`compliance`, m³/Pa): the root pressure and each capacitor's, above
/// P_d. Harmonic by harmonic, p̂ = q̂/(iωC_a + Σ 1/Z_j) and P̂_c,j = p̂ (1 − R_p,j/Z_j).
pub fn compliant_root(
    outlets: &[Rcr],
    compliance: f64,
    flow: &[Complex<f64>],
    period: f64,
    t: f64,
) -> (f64, Vec<f64>) {
    let omega = 2.0 * PI / period;
    let mut root = 0.0;
    let mut capacitors = vec![0.0; outlets.len()];
    for (k, q) in flow.iter().enumerate() {
        let kw = k as f64 * omega;
        let admittance = Complex::new(0.0, kw * compliance)
            + outlets
                .iter()
                .map(|o| Complex::new(1.0, 0.0) / o.impedance(kw))
                .sum::<Complex<f64>>();
        let e = Complex::from_polar(1.0, kw * t);
        let p = q / admittance;
        root += (p * e).re;
        for (c, o) in capacitors.iter_mut().zip(outlets) {
            *c += (p * (Complex::new(1.0, 0.0) - o.proximal / o.impedance(kw)) * e).re;
        }
    }
    (root, capacitors)
}

/// One millimetre of mercury \[Pa\] (conventional: 13.5951 g/cm³ × 9.80665 m/s² × 1 mm).
pub const MMHG: f64 = 133.322387415;

/// Harmonics of the inflow the 0D tuning keeps.
const HARMONICS: usize = 100;

/// The Windkessel of every opening of simulation `sim_name` that has one, in the case's order,
/// with the rule its elements came from (None: given). Tuned outlets (`windkessel = { tune =
/// ... }`) are [`tune`]d together under the inlet's flow waveform (read relative to
/// `case_dir`): R_p the branch's characteristic impedance, pressures relative to the diastolic
/// one (P_d = −p_dia), each capacitor at its periodic value at the run's start time.
pub fn case_outlets(
    case: &Case,
    sim_name: &str,
    case_dir: &Path,
) -> Result<Vec<(String, Windkessel, Option<String>)>, String> {
    let sim = &case.simulation[sim_name];
    let tuned: Vec<(&String, &WindkesselTune)> = sim
        .boundary
        .iter()
        .filter_map(|(o, bc)| match &bc.windkessel {
            Some(WindkesselRule::Tune(t)) => Some((o, t)),
            _ => None,
        })
        .collect();
    let mut out: Vec<(String, Windkessel, Option<String>)> = sim
        .boundary
        .iter()
        .filter_map(|(o, bc)| match bc.windkessel {
            Some(WindkesselRule::Given(w)) => Some((o.clone(), w, None)),
            _ => None,
        })
        .collect();
    let Some(&(_, first)) = tuned.first() else {
        return Ok(out);
    };
    // Validated: an elastic wall and the inlet's flow waveform.
    let wall = sim
        .wall
        .elastic()
        .ok_or("a tuned Windkessel needs an elastic wall")?;
    let (flow, period) = inflow(case, sim_name, case_dir)?;
    let mean_flows: Vec<f64> = tuned.iter().map(|(_, t)| t.share * flow[0].re).collect();
    let proximal = tuned
        .iter()
        .map(|(o, _)| {
            case.characteristic_impedance(wall, o)
                .map(|(z, _)| z)
                .ok_or(format!("simulation.{sim_name}.boundary.{o}: no characteristic impedance (no fluid, or not an opening of this geometry)"))
        })
        .collect::<Result<Vec<f64>, String>>()?;
    let [diastolic, systolic] = first.pressure_mmhg.map(|p| p * MMHG);
    let outlets = tune(
        &flow,
        period,
        &mean_flows,
        &proximal,
        diastolic,
        systolic - diastolic,
    );
    let start = sim.start.time();
    let tau = outlets[0].distal * outlets[0].capacitance;
    let mean = outlets[0].distal * mean_flows[0] + outlets[0].proximal * mean_flows[0];
    for (j, ((o, t), rcr)) in tuned.iter().zip(&outlets).enumerate() {
        let p_c = capacitor_pressure(&outlets, j, &flow, period, start);
        out.push((
            o.to_string(),
            Windkessel {
                proximal_resistance: rcr.proximal,
                capacitance: rcr.capacitance,
                distal_resistance: rcr.distal,
                distal_pressure: -diastolic,
                initial_pressure: Some(p_c - diastolic),
            },
            Some(format!(
                "tuned in the 0D model to {}–{} mmHg at the outlets' root under the inlet's flow, {} of its mean: R_p = ρc/A, R_dC = {tau:.4} s, mean pressure {:.2} mmHg; pressures relative to diastole",
                first.pressure_mmhg[0],
                first.pressure_mmhg[1],
                t.share,
                mean / MMHG
            )),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With C → 0 an RCR is its total resistance; with one harmonic the pressure's range is
    /// 2|Z(ω)||q₁| about the mean.
    #[test]
    fn the_periodic_pressure_is_the_impedance_times_the_flow() {
        let o = [Rcr {
            proximal: 1e8,
            capacitance: 1e-9,
            distal: 1e9,
        }];
        let flow = [Complex::new(2e-6, 0.0), Complex::new(1e-6, 0.5e-6)];
        let (lo, hi) = pressure_range(&o, &flow, 1.0, 4000);
        let z = o[0].impedance(2.0 * PI);
        let mean = 1.1e9 * 2e-6;
        assert!(((hi + lo) / 2.0 - mean).abs() < 1e-3 * mean);
        let amp = z.norm() * flow[1].norm();
        assert!(
            ((hi - lo) / 2.0 - amp).abs() < 1e-4 * amp,
            "{} {amp}",
            (hi - lo) / 2.0
        );
    }

    /// The root's compliance in the time domain: C_a dp/dt = q − Σ (p − P_c,j)/R_p,j and
    /// C_j dP_c,j/dt = (p − P_c,j)/R_p,j − P_c,j/R_d,j (RK4), from the state the frequency domain
    /// gives at t = 0, stays on it through a period; with C_a = 0 the state is the parallel
    /// outlets' ([`periodic_pressure`], [`capacitor_pressure`]).
    #[test]
    fn a_compliant_root_is_periodic_in_the_time_domain() {
        let o = [
            Rcr {
                proximal: 2.6e8,
                capacitance: 7.5e-11,
                distal: 6.8e9,
            },
            Rcr {
                proximal: 3.8e8,
                capacitance: 6.2e-11,
                distal: 8.3e9,
            },
        ];
        let flow = [
            Complex::new(3.5e-6, 0.0),
            Complex::new(1.0e-6, -2.0e-6),
            Complex::new(-0.5e-6, 0.6e-6),
        ];
        let period = 0.951;
        let (p0, pc0) = compliant_root(&o, 0.0, &flow, period, 0.3);
        assert!((p0 - periodic_pressure(&o, &flow, period, 0.3)).abs() < 1e-9 * p0);
        for (j, pc) in pc0.iter().enumerate() {
            assert!((pc - capacitor_pressure(&o, j, &flow, period, 0.3)).abs() < 1e-9 * pc);
        }
        let c_a = 2e-10;
        let q = |t: f64| -> f64 {
            flow.iter()
                .enumerate()
                .map(|(k, q)| (q * Complex::from_polar(1.0, 2.0 * PI * k as f64 * t / period)).re)
                .sum()
        };
        let rate = |t: f64, x: &[f64; 3]| -> [f64; 3] {
            let out: Vec<f64> = (0..2).map(|j| (x[0] - x[j + 1]) / o[j].proximal).collect();
            [
                (q(t) - out[0] - out[1]) / c_a,
                (out[0] - x[1] / o[0].distal) / o[0].capacitance,
                (out[1] - x[2] / o[1].distal) / o[1].capacitance,
            ]
        };
        let (p, pc) = compliant_root(&o, c_a, &flow, period, 0.0);
        let mut x = [p, pc[0], pc[1]];
        let n = 20_000;
        let h = period / n as f64;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let t = i as f64 * h;
            let add = |x: &[f64; 3], k: &[f64; 3], s: f64| std::array::from_fn(|c| x[c] + s * k[c]);
            let k1 = rate(t, &x);
            let k2 = rate(t + h / 2.0, &add(&x, &k1, h / 2.0));
            let k3 = rate(t + h / 2.0, &add(&x, &k2, h / 2.0));
            let k4 = rate(t + h, &add(&x, &k3, h));
            x = std::array::from_fn(|c| {
                x[c] + h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
            });
            let (p, pc) = compliant_root(&o, c_a, &flow, period, t + h);
            let exact = [p, pc[0], pc[1]];
            worst = worst.max(
                (0..3)
                    .map(|c| (x[c] - exact[c]).abs() / exact[c].abs())
                    .fold(0.0, f64::max),
            );
        }
        // Measured: 3.7e-15.
        assert!(
            worst < 1e-13,
            "time domain off the periodic state by {worst:e}"
        );
    }

    /// The tuned pair meets its targets, splits the mean flow as asked and keeps R_p.
    #[test]
    fn tuning_meets_the_diastolic_and_systolic_pressures() {
        let flow = [
            Complex::new(3.5e-6, 0.0),
            Complex::new(1.0e-6, -2.0e-6),
            Complex::new(-0.5e-6, 0.6e-6),
        ];
        let o = tune(
            &flow,
            0.951,
            &[1.925e-6, 1.575e-6],
            &[2.6e8, 3.8e8],
            10666.0,
            5333.0,
        );
        let (lo, hi) = pressure_range(&o, &flow, 0.951, 2000);
        assert!((lo - 10666.0).abs() < 1e-6 * 10666.0, "diastole {lo}");
        assert!(
            (hi - lo - 5333.0).abs() < 1e-6 * 5333.0,
            "pulse {}",
            hi - lo
        );
        let g: Vec<f64> = o.iter().map(|o| 1.0 / (o.proximal + o.distal)).collect();
        assert!((g[1] / (g[0] + g[1]) - 0.45).abs() < 1e-12);
        assert_eq!(o[0].proximal, 2.6e8);
    }

    /// The carotid case's tuned outlets: the 0D pressure at their root runs 80–120 mmHg under
    /// the case's inflow, R_p is each branch's ρc/A (so it follows √E), the mean flow splits
    /// 0.45 to the ECA, and the elements are those the case held by hand until 2026-12-24 (five
    /// digits, printed by the same tuning then).
    #[test]
    fn the_carotid_case_tunes_its_outlets() {
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let file = repo.join("cases/carotid.toml");
        let text = std::fs::read_to_string(&file).unwrap();
        let case = Case::parse(&text, &file, "carotid").unwrap();
        let cases = repo.join("cases");
        let sim = "pulsatile-windkessel";
        let outlets = case_outlets(&case, sim, &cases).unwrap();
        let names: Vec<&str> = outlets.iter().map(|(o, ..)| o.as_str()).collect();
        assert_eq!(names, ["outlet_eca", "outlet_ica"]);
        assert!(outlets.iter().all(|(.., rule)| rule.is_some()));
        let rcr: Vec<Rcr> = outlets
            .iter()
            .map(|(_, w, _)| Rcr {
                proximal: w.proximal_resistance,
                capacitance: w.capacitance,
                distal: w.distal_resistance,
            })
            .collect();
        let wall = case.simulation[sim].wall.elastic().unwrap();
        for ((o, ..), r) in outlets.iter().zip(&rcr) {
            let (z, _) = case.characteristic_impedance(wall, o).unwrap();
            assert_eq!(r.proximal, z, "{o}");
        }
        let g: Vec<f64> = rcr.iter().map(|o| 1.0 / (o.proximal + o.distal)).collect();
        assert!((g[0] / (g[0] + g[1]) - 0.45).abs() < 1e-12, "ECA share");
        let w = pipeline::waveform::Waveform::read(cases.join("waveforms/ica_flow_normalized.txt"))
            .unwrap();
        let flow: Vec<Complex<f64>> = w
            .fourier(HARMONICS)
            .iter()
            .map(|c| c * 3.489173117391217e-6)
            .collect();
        let (lo, hi) = pressure_range(&rcr, &flow, w.period(), 2000);
        assert!(
            (lo / MMHG - 80.0).abs() < 1e-6,
            "diastole {} mmHg",
            lo / MMHG
        );
        assert!(
            (hi / MMHG - 120.0).abs() < 1e-6,
            "systole {} mmHg",
            hi / MMHG
        );
        // The case's former numbers (ECA, ICA): R_p, C, R_d and the capacitors' start above
        // diastole; the pressures then used 133.322 Pa/mmHg, 2.9e-6 below the conventional one.
        let by_hand = [
            (3.84631e8, 6.19675e-11, 8.29144e9, -189.03),
            (2.64061e8, 7.51769e-11, 6.83454e9, -147.54),
        ];
        for ((o, w, _), (r_p, c, r_d, p_c)) in outlets.iter().zip(by_hand) {
            let close = |a: f64, b: f64| (a / b - 1.0).abs() < 2e-5;
            assert!(
                close(w.proximal_resistance, r_p),
                "{o} R_p {}",
                w.proximal_resistance
            );
            assert!(close(w.capacitance, c), "{o} C {}", w.capacitance);
            assert!(
                close(w.distal_resistance, r_d),
                "{o} R_d {}",
                w.distal_resistance
            );
            let p0 = w.initial_pressure.unwrap();
            assert!((p0 - p_c).abs() < 0.05, "{o} P_c(0) {p0}");
            assert!((w.distal_pressure + 80.0 * MMHG).abs() < 1e-9);
        }
    }
}
