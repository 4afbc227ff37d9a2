//! Quadrature rules on the reference tetrahedron {x, y, z ≥ 0, x + y + z ≤ 1} and triangle,
//! built by collapsing a tensor Gauss–Legendre rule on the cube (Duffy): exact for polynomials
//! of the requested degree, with positive weights, for any degree. They use more points than
//! the optimal symmetric rules (48 for degree 5 against 14); what they buy is that every
//! degree is available and correct by construction. [`QuadratureRule::tet_symmetric`] gives
//! the fully symmetric, positive-weight rules with the fewest points known to degree 5 (the
//! element kernels' rule) and falls back to the collapsed ones above.

/// Points in barycentric coordinates (L0..L3 for the tetrahedron, L0..L2 for the triangle; the
/// unused fourth is 0) and weights summing to the reference measure (1/6 or 1/2).
#[derive(Debug, Clone)]
pub struct QuadratureRule {
    pub points: Vec<[f64; 4]>,
    pub weights: Vec<f64>,
}

/// n-point Gauss–Legendre nodes and weights on [−1, 1], exact for degree 2n − 1 (Newton on
/// P_n from the Chebyshev guesses).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let pk = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = pk;
            }
            let p = if n == 0 {
                1.0
            } else if n == 1 {
                x
            } else {
                p1
            };
            let pm1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * p - pm1) / (x * x - 1.0);
            let dx = p / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn points_for(degree: usize) -> usize {
    degree / 2 + 1
}

impl QuadratureRule {
    /// A rule on the tetrahedron exact for polynomials of total degree `degree`.
    /// x = u, y = v(1 − u), z = w(1 − u)(1 − v), with Jacobian (1 − u)²(1 − v): the integrand
    /// gains degree 2 in u and 1 in v, hence more points in those directions.
    pub fn tet(degree: usize) -> QuadratureRule {
        let gu = gauss_legendre(points_for(degree + 2));
        let gv = gauss_legendre(points_for(degree + 1));
        let gw = gauss_legendre(points_for(degree));
        let mut points = Vec::new();
        let mut weights = Vec::new();
        for &(a, wa) in &gu {
            for &(b, wb) in &gv {
                for &(c, wc) in &gw {
                    let (u, v, w) = ((a + 1.0) / 2.0, (b + 1.0) / 2.0, (c + 1.0) / 2.0);
                    let (x, y, z) = (u, v * (1.0 - u), w * (1.0 - u) * (1.0 - v));
                    points.push([1.0 - x - y - z, x, y, z]);
                    weights.push(wa * wb * wc * (1.0 - u).powi(2) * (1.0 - v) / 8.0);
                }
            }
        }
        QuadratureRule { points, weights }
    }

    /// A fully symmetric rule on the tetrahedron with positive weights, exact to `degree`: the
    /// centroid (degree ≤ 1), 4 points (degree 2), 14 points (degrees 3–5: the degree-5 rule
    /// of Walkington (2000) and Witherden & Vincent (2015), two vertex orbits (a, a, a, 1 − 3a)
    /// and one edge orbit (b, b, ½ − b, ½ − b); its parameters solved here to round-off from
    /// the moment equations). Above degree 5, the collapsed rule [`QuadratureRule::tet`].
    pub fn tet_symmetric(degree: usize) -> QuadratureRule {
        let vertex_orbit = |a: f64| {
            (0..4).map(move |i| {
                let mut l = [a; 4];
                l[i] = 1.0 - 3.0 * a;
                l
            })
        };
        match degree {
            0 | 1 => QuadratureRule {
                points: vec![[0.25; 4]],
                weights: vec![1.0 / 6.0],
            },
            2 => QuadratureRule {
                points: vertex_orbit((5.0 - 5f64.sqrt()) / 20.0).collect(),
                weights: vec![1.0 / 24.0; 4],
            },
            3..=5 => {
                const ORBITS: [(f64, f64); 2] = [
                    (0.112_687_925_718_016_83, 0.310_885_919_263_300_6),
                    (0.073_493_043_116_362_32, 0.092_735_250_310_891_44),
                ];
                const EDGE: (f64, f64) = (0.042_546_020_777_080_54, 0.045_503_704_125_648_4);
                let mut points = Vec::with_capacity(14);
                let mut weights = Vec::with_capacity(14);
                for (w, a) in ORBITS {
                    points.extend(vertex_orbit(a));
                    weights.extend([w / 6.0; 4]);
                }
                for i in 0..4 {
                    for j in i + 1..4 {
                        let mut l = [0.5 - EDGE.1; 4];
                        l[i] = EDGE.1;
                        l[j] = EDGE.1;
                        points.push(l);
                        weights.push(EDGE.0 / 6.0);
                    }
                }
                QuadratureRule { points, weights }
            }
            _ => QuadratureRule::tet(degree),
        }
    }

    /// A rule on the triangle exact for polynomials of total degree `degree`.
    pub fn tri(degree: usize) -> QuadratureRule {
        let gu = gauss_legendre(points_for(degree + 1));
        let gv = gauss_legendre(points_for(degree));
        let mut points = Vec::new();
        let mut weights = Vec::new();
        for &(a, wa) in &gu {
            for &(b, wb) in &gv {
                let (u, v) = ((a + 1.0) / 2.0, (b + 1.0) / 2.0);
                let (x, y) = (u, v * (1.0 - u));
                points.push([1.0 - x - y, x, y, 0.0]);
                weights.push(wa * wb * (1.0 - u) / 4.0);
            }
        }
        QuadratureRule { points, weights }
    }

    pub fn len(&self) -> usize {
        self.weights.len()
    }

    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factorial(n: u32) -> f64 {
        (1..=n).map(f64::from).product()
    }

    #[test]
    fn gauss_legendre_integrates_to_its_degree() {
        for n in 1..8 {
            let g = gauss_legendre(n);
            for k in 0..2 * n {
                let got: f64 = g.iter().map(|(x, w)| w * x.powi(k as i32)).sum();
                let want = if k % 2 == 1 {
                    0.0
                } else {
                    2.0 / (k as f64 + 1.0)
                };
                assert!((got - want).abs() < 1e-14, "n {n} k {k}: {got} vs {want}");
            }
        }
    }

    /// ∫ x^a y^b z^c over the unit tetrahedron = a! b! c! / (a + b + c + 3)!, for the collapsed
    /// and the symmetric rules (which must also keep their points inside, weights positive).
    #[test]
    fn tet_rules_are_exact_to_their_degree() {
        let rules = (0..9).flat_map(|d| {
            [
                (d, QuadratureRule::tet(d)),
                (d, QuadratureRule::tet_symmetric(d)),
            ]
        });
        for (degree, q) in rules {
            assert!(q.weights.iter().all(|&w| w > 0.0));
            assert!(q.points.iter().all(
                |l| l.iter().all(|&x| x >= 0.0) && (l.iter().sum::<f64>() - 1.0).abs() < 1e-15
            ));
            for a in 0..=degree {
                for b in 0..=degree - a {
                    for c in 0..=degree - a - b {
                        let got: f64 = q
                            .points
                            .iter()
                            .zip(&q.weights)
                            .map(|(l, w)| {
                                w * l[1].powi(a as i32) * l[2].powi(b as i32) * l[3].powi(c as i32)
                            })
                            .sum();
                        let want = factorial(a as u32) * factorial(b as u32) * factorial(c as u32)
                            / factorial((a + b + c + 3) as u32);
                        assert!(
                            (got - want).abs() < 1e-15,
                            "degree {degree} x^{a}y^{b}z^{c}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }

    /// ∫ x^a y^b over the unit triangle = a! b! / (a + b + 2)!.
    #[test]
    fn tri_rules_are_exact_to_their_degree() {
        for degree in 0..9 {
            let q = QuadratureRule::tri(degree);
            for a in 0..=degree {
                for b in 0..=degree - a {
                    let got: f64 = q
                        .points
                        .iter()
                        .zip(&q.weights)
                        .map(|(l, w)| w * l[1].powi(a as i32) * l[2].powi(b as i32))
                        .sum();
                    let want =
                        factorial(a as u32) * factorial(b as u32) / factorial((a + b + 2) as u32);
                    assert!(
                        (got - want).abs() < 1e-15,
                        "degree {degree} x^{a}y^{b}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
