//! PROVISIONAL: replaced by the full module (accuracy table, Mittag-Leffler tests).

use super::FractionalZener;
use num_complex::Complex64;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeBand {
    pub min_hz: f64,
    pub max_hz: f64,
}

impl Default for ModeBand {
    fn default() -> Self {
        ModeBand {
            min_hz: 0.5,
            max_hz: 80.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    pub weight_pa: f64,
    pub tau_s: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModeSeries {
    spring_pa: f64,
    modes: Vec<Mode>,
}

impl ModeSeries {
    pub fn new(law: &FractionalZener, band: ModeBand) -> ModeSeries {
        let a = law.alpha();
        let tau = law.b_s_alpha().powf(1.0 / a);
        let dg = law.c2_pa_s_alpha() / law.b_s_alpha() - law.c1_pa();
        let du = if a > 0.7 { 0.25 } else { 0.5 };
        let lo = (1.0 / (2.0 * std::f64::consts::PI * band.max_hz) * 1e-4 / tau).ln();
        let hi = (1.0 / (2.0 * std::f64::consts::PI * band.min_hz) * 1e4 / tau).ln();
        let mut spring = law.k_pa() + law.c1_pa();
        let mut modes = Vec::new();
        let h = |u: f64| {
            (a * std::f64::consts::PI).sin()
                / (2.0 * std::f64::consts::PI * ((a * u).cosh() + (a * std::f64::consts::PI).cos()))
        };
        let n = ((hi - lo) / du).ceil() as usize;
        for j in 0..=n {
            let u = lo + j as f64 * du;
            modes.push(Mode {
                weight_pa: dg * h(u) * du,
                tau_s: tau * u.exp(),
            });
        }
        // Slow tail lumped into the spring.
        let mut u = hi + du;
        while u < hi + 200.0 {
            spring += dg * h(u) * du;
            u += du;
        }
        ModeSeries {
            spring_pa: spring,
            modes,
        }
    }
    pub fn spring_pa(&self) -> f64 {
        self.spring_pa
    }
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }
    pub fn modulus_pa(&self, omega_rad_s: f64) -> Complex64 {
        let mut g = Complex64::new(self.spring_pa, 0.0);
        for m in &self.modes {
            let s = Complex64::new(0.0, omega_rad_s * m.tau_s);
            g += m.weight_pa * s / (1.0 + s);
        }
        g
    }
    pub fn stepper(&self, dt_s: f64) -> ModeStepper {
        let decay: Vec<f64> = self.modes.iter().map(|m| (-dt_s / m.tau_s).exp()).collect();
        let gain: Vec<f64> = self
            .modes
            .iter()
            .zip(&decay)
            .map(|(m, e)| m.weight_pa * m.tau_s * (1.0 - e) / dt_s)
            .collect();
        let instant = self.spring_pa + gain.iter().sum::<f64>();
        ModeStepper {
            spring_pa: self.spring_pa,
            instant_pa: instant,
            q: vec![0.0; decay.len()],
            decay,
            gain,
            strain: 0.0,
            history: 0.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModeStepper {
    spring_pa: f64,
    instant_pa: f64,
    decay: Vec<f64>,
    gain: Vec<f64>,
    q: Vec<f64>,
    strain: f64,
    history: f64,
}

impl ModeStepper {
    pub fn instant_stiffness_pa(&self) -> f64 {
        self.instant_pa
    }
    /// σ_{n+1} = instant·ε_{n+1} + history for the pending step.
    pub fn history_pa(&self) -> f64 {
        self.history
    }
    pub fn commit(&mut self, strain_next: f64) {
        let d = strain_next - self.strain;
        let mut hist = 0.0;
        for ((q, e), r) in self.q.iter_mut().zip(&self.decay).zip(&self.gain) {
            *q = *e * *q + *r * d;
            hist += *e * *q;
        }
        self.strain = strain_next;
        let r: f64 = self.instant_pa - self.spring_pa;
        self.history = hist - r * strain_next;
    }
    pub fn stress_pa(&self) -> f64 {
        self.spring_pa * self.strain + self.q.iter().sum::<f64>()
    }
}
