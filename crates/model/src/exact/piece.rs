//! One linear piece in closed form, written as an increment from its start.
//!
//! Between kinks the gear obeys `x'' + c x' + a x = f₀ + f₁ cos(τ + Θ)` with constants
//! `c = 2ζ/ω`, `a = k g'/ω²` and `f₀ = (B₀ − k·g(0))/ω²` of the piece's contact (`g(0) = η`
//! on the back flank). With the harmonic particular solution
//! `x_h = α cos φ + β sin φ`, `φ = τ + Θ`, `α = f₁(a − 1)/Δ`, `β = f₁ c/Δ`,
//! `Δ = (a − 1)² + c²`, the rest `z = y − y_h` solves `z' = A z + (0, f₀)`, so
//!
//! ```text
//! y(τ₀ + t) − y(τ₀) = ∫₀ᵗ E · w + (y_h(τ₀ + t) − y_h(τ₀)),    w = z'(τ₀)
//! ```
//!
//! with `∫₀ᵗ E = [[h + cP, P], [−aP, h]]` from [`Kernel`]. The harmonic increment uses the
//! form `cos(φ₀ + t) − cos φ₀ = −(1 − cos t) cos φ₀ − sin t sin φ₀`, with `sin t` and the versine
//! `1 − cos t` each to its own relative accuracy ([`super::trig`]). Every term is
//! `O(t)` with its own relative accuracy, so a piece that starts on an edge sees `x` near the
//! edge to full relative precision.

use super::kernel::Kernel;

/// The constants of one piece's equation `x'' + c x' + a x = f₀ + f₁ cos(τ + Θ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    pub a: f64,
    pub c: f64,
    pub f0: f64,
    pub f1: f64,
    pub theta: f64,
}

/// The closed-form solution of one piece from `(τ₀, x₀, v₀)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// The start as observers see the time (the unwrapped `τ`); the piece's own arguments are
    /// durations from it.
    pub tau0: f64,
    /// The start in the integration's own clock (a phase within a forcing period, once the
    /// trajectory's clock wraps), from which the forcing's phase was taken.
    pub s0: f64,
    pub x0: f64,
    pub v0: f64,
    kernel: Kernel,
    f0: f64,
    f1: f64,
    /// The harmonic particular solution `α cos φ + β sin φ`.
    alpha: f64,
    beta: f64,
    /// `√(α² + β²)`, which every bound of the crossing search uses.
    amplitude: f64,
    cos0: f64,
    sin0: f64,
    /// `w = z'(τ₀)`: the homogeneous part's velocity and acceleration at the start.
    w: [f64; 2],
    /// Near resonance: `(x, v)` from the response from rest to the harmonic forcing
    /// ([`Piece::resonant_state`]), not from the particular solution.
    resonant: bool,
}

/// Where the harmonic particular solution's amplitude exceeds this many times `f₁` (so
/// `(a − 1)² + c² < 1/16²`, an underdamped piece near resonance), a piece's state is written as
/// the response from rest to the forcing, without the particular solution: the latter and the
/// homogeneous part that matches it cancel to about `ε·f₁/√((a − 1)² + c²)`.
const RESONANT_FROM: f64 = 16.0;

/// The solution at one time of a piece, with the parts the crossing search needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointOnPiece {
    pub x: f64,
    pub v: f64,
    /// `x''` from the equation.
    pub acc: f64,
    /// `(z_v, z_v')`, the homogeneous part's velocity and acceleration.
    pub w: [f64; 2],
    /// `(cos φ, sin φ)` of the forcing's phase `φ = τ + Θ` there.
    pub phase: [f64; 2],
}

/// The parts of a piece that depend on its equation alone, `(a, c, f₁)`: the kernel and the
/// harmonic particular solution. A trajectory meets the same few equations over and over, so
/// the driver keeps these and builds each piece from them ([`Piece::from_shape`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    kernel: Kernel,
    f1: f64,
    alpha: f64,
    beta: f64,
    amplitude: f64,
}

impl Shape {
    pub fn new(a: f64, c: f64, f1: f64) -> Shape {
        let den = (a - 1.0) * (a - 1.0) + c * c;
        // Undamped resonance (c = 0, a = 1) has no harmonic particular solution; the model's
        // default damping keeps Δ ≥ c² > 0.
        let (alpha, beta) = if den > 0.0 { (f1 * (a - 1.0) / den, f1 * c / den) } else { (0.0, 0.0) };
        // Where Δ underflows (c² below the smallest double at resonance) the forcing has no
        // particular solution in doubles: an infinite amplitude, which the driver refuses.
        let amplitude = if den > 0.0 || f1 == 0.0 { alpha.hypot(beta) } else { f64::INFINITY };
        Shape { kernel: Kernel::new(a, c), f1, alpha, beta, amplitude }
    }

    /// The harmonic particular solution's amplitude `√(α² + β²)`.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Whether this is the shape of `(a, c, f₁)`.
    #[inline]
    pub fn is_for(&self, a: f64, c: f64, f1: f64) -> bool {
        self.kernel.a == a && self.kernel.c == c && self.f1 == f1
    }
}

impl Piece {
    pub fn new(coef: &Coefficients, tau0: f64, x0: f64, v0: f64) -> Piece {
        Piece::from_shape(&Shape::new(coef.a, coef.c, coef.f1), coef.f0, coef.theta, tau0, x0, v0)
    }

    /// The piece of `shape` (that of `(a, c, f₁)`) with forcing `f₀`, phase `Θ`, from
    /// `(τ₀, x₀, v₀)`: the same as [`Piece::new`] with those coefficients.
    #[inline]
    pub fn from_shape(shape: &Shape, f0: f64, theta: f64, tau0: f64, x0: f64, v0: f64) -> Piece {
        Piece::from_shape_at(shape, f0, theta, tau0, tau0, x0, v0)
    }

    /// [`Piece::from_shape`] from the clock's time `s0` (the forcing's phase is `s0 + Θ`),
    /// shown to observers as `tau0`.
    #[inline]
    pub fn from_shape_at(shape: &Shape, f0: f64, theta: f64, s0: f64, tau0: f64, x0: f64, v0: f64) -> Piece {
        let Shape { kernel, f1, alpha, beta, amplitude } = *shape;
        let (a, c) = (kernel.a, kernel.c);
        // The phase from the exact sum s₀ + Θ: its rounding would cost ulp(s₀)/2 of phase.
        let (sin0, cos0) = super::trig::sin_cos_phase(s0, theta);
        let xh0 = alpha * cos0 + beta * sin0;
        let vh0 = -alpha * sin0 + beta * cos0;
        let zv = v0 - vh0;
        let w = [zv, f0 - a * (x0 - xh0) - c * zv];
        let resonant = amplitude > RESONANT_FROM * f1.abs() && kernel.a > 0.25 * c * c;
        Piece { tau0, s0, x0, v0, kernel, f0, f1, alpha, beta, amplitude, cos0, sin0, w, resonant }
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// The constant and harmonic forcing `(f₀, f₁)` of the piece's equation.
    pub fn forcing(&self) -> (f64, f64) {
        (self.f0, self.f1)
    }

    /// The amplitude `√(α² + β²)` of the harmonic part, which bounds `|x_h''|` and `|x_h'''|`.
    pub fn harmonic_amplitude(&self) -> f64 {
        self.amplitude
    }

    /// `(x, v)` at `τ₀ + t`.
    #[inline]
    pub fn state(&self, t: f64) -> [f64; 2] {
        let p = self.point(t);
        [p.x, p.v]
    }

    /// The solution at `τ₀ + t` with its acceleration, homogeneous part and forcing phase.
    #[inline]
    pub fn point(&self, t: f64) -> PointOnPiece {
        let k = &self.kernel;
        let (a, c) = (k.a, k.c);
        let (h, p) = k.hp(t);
        let [w0, w1] = self.w;
        // The harmonic increments, from `sin t` and `1 − cos t` with their relative accuracy.
        let (sin_t, vers) = super::trig::sin_versine(t);
        let cos_m1 = -vers;
        let dcos = self.cos0 * cos_m1 - self.sin0 * sin_t;
        let dsin = self.sin0 * cos_m1 + self.cos0 * sin_t;
        let dxh = self.alpha * dcos + self.beta * dsin;
        let dvh = -self.alpha * dsin + self.beta * dcos;
        let (x, v) = if self.resonant {
            self.resonant_state(t, h, p, sin_t, vers)
        } else {
            (self.x0 + ((h + c * p) * w0 + p * w1 + dxh), self.v0 + ((-a * p * w0 + h * w1) + dvh))
        };
        let (cos_phi, sin_phi) = (self.cos0 + dcos, self.sin0 + dsin);
        let acc = self.f0 + self.f1 * cos_phi - a * x - c * v;
        // z_v = v − v_h and z_v' = x'' + x_h.
        let xh = self.alpha * cos_phi + self.beta * sin_phi;
        let vh = -self.alpha * sin_phi + self.beta * cos_phi;
        PointOnPiece { x, v, acc, w: [v - vh, acc + xh], phase: [cos_phi, sin_phi] }
    }

    /// `(x, v)` at `τ₀ + t` near resonance, given `h(t)`, `P(t)`, `sin t` and `1 − cos t`: the
    /// free response from `(x₀, v₀)` under the constant forcing, plus the response from rest to
    /// `f₁ cos(φ₀ + s)`, which is `f₁ Re(e^{iφ₀} e[r₁, r₂, i](t))` with the divided differences
    /// of `r ↦ eʳᵗ` over the roots `r₁,₂ = −c/2 ± iq` and `i`. `r₁` is near `i`, so
    /// `e[r₁, i] = e^{it}·t·φ₁((r₁ − i)t)` (`φ₁(z) = (eᶻ − 1)/z` by its series), with
    /// `q − 1 = (a − 1 − c²/4)/(q + 1)`; the other differences have denominators near `2i`.
    /// Every term is of the size of the result: nothing of size `f₁/√((a − 1)² + c²)` cancels.
    fn resonant_state(&self, t: f64, h: f64, p: f64, sin_t: f64, vers: f64) -> (f64, f64) {
        let (a, c) = (self.kernel.a, self.kernel.c);
        let w1 = self.f0 - a * self.x0 - c * self.v0;
        let x_free = self.x0 + ((h + c * p) * self.v0 + p * w1);
        let v_free = self.v0 + (-a * p * self.v0 + h * w1);
        let s = 0.5 * c;
        let q = (a - s * s).sqrt();
        let q_m1 = ((a - 1.0) - s * s) / (q + 1.0);
        let eit = Cx::new(1.0 - vers, sin_t);
        let (r1, r2) = (Cx::new(-s, q), Cx::new(-s, -q));
        let e1 = eit.mul(phi1(Cx::new(-s * t, q_m1 * t))).scale(t);
        let (sq, cq) = (q * t).sin_cos();
        let e_r2 = Cx::new(cq, -sq).scale((-s * t).exp());
        let e2 = e_r2.sub(eit).div(Cx::new(-s, -q - 1.0));
        // 1/(r₁ − r₂) = 1/(2iq).
        let inv = Cx::new(0.0, -0.5 / q);
        let e3 = e1.sub(e2).mul(inv);
        let de3 = r1.mul(e1).sub(r2.mul(e2)).mul(inv);
        let ph = Cx::new(self.cos0, self.sin0);
        (x_free + self.f1 * ph.mul(e3).re, v_free + self.f1 * ph.mul(de3).re)
    }

    /// The solution at the start, from the initial state alone (no closed-form evaluation).
    pub fn start(&self) -> PointOnPiece {
        let k = &self.kernel;
        let acc = self.f0 + self.f1 * self.cos0 - k.a * self.x0 - k.c * self.v0;
        PointOnPiece { x: self.x0, v: self.v0, acc, w: self.w, phase: [self.cos0, self.sin0] }
    }

    /// `x'''` at a point of the piece, from the equation differentiated once.
    #[inline]
    pub fn jerk(&self, p: &PointOnPiece) -> f64 {
        let k = &self.kernel;
        -self.f1 * p.phase[1] - k.a * p.v - k.c * p.acc
    }

    /// `x''''` at a point of the piece, from the equation differentiated twice.
    #[inline]
    pub fn snap(&self, p: &PointOnPiece) -> f64 {
        let k = &self.kernel;
        -self.f1 * p.phase[0] - k.a * p.acc - k.c * self.jerk(p)
    }

    /// Bounds of `|x'''|`, `|x''''|` and `|x⁽⁵⁾|` on the rest of the piece from the point
    /// `p`: the harmonic part's derivatives are at most its amplitude, and the homogeneous
    /// part's energies `u⁽ᵏ⁺¹⁾² + a u⁽ᵏ⁾²` (`u = z_v`, which solves `u'' + c u' + a u = 0`)
    /// cannot grow (`c ≥ 0`).
    #[inline]
    pub fn derivative_bounds_from(&self, p: &PointOnPiece) -> [f64; 3] {
        let (a, c) = (self.kernel.a, self.kernel.c);
        let [u, du] = p.w;
        let ddu = -c * du - a * u;
        let d3u = -c * ddu - a * du;
        let d4u = -c * d3u - a * ddu;
        let r = self.amplitude;
        // A little headroom for the rounding of the bounds themselves.
        let pad = |m: f64| m * (1.0 + 1e-12) + 1e-300;
        [
            pad(r + (ddu * ddu + a * du * du).sqrt()),
            pad(r + (d3u * d3u + a * ddu * ddu).sqrt()),
            pad(r + (d4u * d4u + a * d3u * d3u).sqrt()),
        ]
    }

    /// The piece's transition matrix `∂y(τ₀ + t)/∂y(τ₀)`, row-major.
    #[inline]
    pub fn transition(&self, t: f64) -> [[f64; 2]; 2] {
        self.kernel.transition(t)
    }
}

/// A complex number, for the resonant form's divided differences.
#[derive(Debug, Clone, Copy)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    fn new(re: f64, im: f64) -> Cx {
        Cx { re, im }
    }
    fn mul(self, o: Cx) -> Cx {
        Cx::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn sub(self, o: Cx) -> Cx {
        Cx::new(self.re - o.re, self.im - o.im)
    }
    fn scale(self, k: f64) -> Cx {
        Cx::new(self.re * k, self.im * k)
    }
    fn div(self, o: Cx) -> Cx {
        let d = o.re * o.re + o.im * o.im;
        Cx::new((self.re * o.re + self.im * o.im) / d, (self.im * o.re - self.re * o.im) / d)
    }
}

/// `φ₁(z) = (eᶻ − 1)/z`, to its relative accuracy for small `|z|` too.
fn phi1(z: Cx) -> Cx {
    if z.re.hypot(z.im) < 0.5 {
        // Σ zᵏ/(k + 1)!, the tail past k = 18 under 1e-17 for |z| < 1/2.
        let mut inv_fact = [1.0f64; 21];
        for k in 1..21 {
            inv_fact[k] = inv_fact[k - 1] / k as f64;
        }
        let mut acc = Cx::new(inv_fact[20], 0.0);
        for k in (0..19).rev() {
            acc = acc.mul(z);
            acc.re += inv_fact[k + 1];
        }
        acc
    } else {
        let e = z.re.exp();
        let (sn, cs) = z.im.sin_cos();
        Cx::new(e * cs - 1.0, e * sn).div(z)
    }
}
