//! The plotted series of a run, downsampled as the samples arrive: a min/max envelope of at
//! most [`PLOT_POINTS`] points per series.

use crate::simulate::Sample;
use nalgebra::Vector3;

/// At most this many points are kept (and drawn) per plotted series.
pub const PLOT_POINTS: usize = 2000;

/// One bucket of an envelope: its lowest and highest point (t, v).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bucket {
    lo: (f64, f64),
    hi: (f64, f64),
}

impl Bucket {
    fn new(p: (f64, f64)) -> Bucket {
        Bucket { lo: p, hi: p }
    }
    fn add(&mut self, p: (f64, f64)) {
        if p.1 < self.lo.1 {
            self.lo = p;
        }
        if p.1 > self.hi.1 {
            self.hi = p;
        }
    }
    fn merge(a: Bucket, b: Bucket) -> Bucket {
        let mut m = a;
        m.add(b.lo);
        m.add(b.hi);
        m
    }
    fn points(&self, out: &mut Vec<(f64, f64)>) {
        if self.lo == self.hi {
            out.push(self.lo);
        } else if self.lo.0 <= self.hi.0 {
            out.extend([self.lo, self.hi]);
        } else {
            out.extend([self.hi, self.lo]);
        }
    }
}

/// A downsampled series for a plot: consecutive samples are grouped into buckets of `stride`
/// samples, each keeping its lowest and highest point (so peaks survive); when the buckets
/// reach half of [`PLOT_POINTS`], neighbours are merged and the stride doubles. Memory is
/// bounded whatever the number of samples, and the result depends only on the samples.
#[derive(Debug, Clone)]
pub struct Envelope {
    stride: usize,
    full: Vec<Bucket>,
    open: Option<(Bucket, usize)>,
}

impl Default for Envelope {
    fn default() -> Envelope {
        Envelope::new()
    }
}

impl Envelope {
    const BUCKETS: usize = PLOT_POINTS / 2;

    /// An empty envelope.
    pub fn new() -> Envelope {
        Envelope {
            stride: 1,
            full: Vec::with_capacity(Self::BUCKETS),
            open: None,
        }
    }

    /// Add a point; non-finite points are not plotted.
    pub fn push(&mut self, t: f64, v: f64) {
        if !t.is_finite() || !v.is_finite() {
            return;
        }
        let (b, n) = match self.open.take() {
            None => (Bucket::new((t, v)), 1),
            Some((mut b, n)) => {
                b.add((t, v));
                (b, n + 1)
            }
        };
        if n < self.stride {
            self.open = Some((b, n));
            return;
        }
        self.full.push(b);
        if self.full.len() >= Self::BUCKETS {
            let half = self.full.len() / 2;
            for i in 0..half {
                self.full[i] = Bucket::merge(self.full[2 * i], self.full[2 * i + 1]);
            }
            if self.full.len() % 2 == 1 {
                self.full[half] = self.full[self.full.len() - 1];
                self.full.truncate(half + 1);
            } else {
                self.full.truncate(half);
            }
            self.stride *= 2;
        }
    }

    /// The points to draw, (time s, value), in time order.
    pub fn points(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(2 * self.full.len() + 2);
        for b in &self.full {
            b.points(&mut out);
        }
        if let Some((b, _)) = &self.open {
            b.points(&mut out);
        }
        out
    }
}

/// The series kept for the plots of a run (each against time, s), handed to a
/// [`super::PlotRenderer`] when the folder is finished.
#[derive(Debug, Clone)]
pub struct Plots {
    /// Kinetic, potential, elastic and total energy, J.
    pub energy: [Envelope; 4],
    /// The relative drift of the total energy (dimensionless).
    pub drift: Envelope,
    /// |H|, the angular momentum about the mass centre, kg m^2/s.
    pub h_norm: Envelope,
    /// The linear momentum's x, y, z in R, kg m/s.
    pub p: [Envelope; 3],
    /// The vertical ground force (z in R) per contact, in the contacts' order, N.
    pub contact_fz: Vec<Envelope>,
    /// The vertical component of the total contact force, N.
    pub total_fz: Envelope,
    /// |M| of the total joint moment per joint (body order), N m.
    pub joint_m: Vec<Envelope>,
    /// The mass centre's x, y, z in R, m.
    pub com: [Envelope; 3],
}

impl Plots {
    /// Empty series for a model of `bodies` bodies (the contacts are set by the first
    /// sample).
    pub(crate) fn new(bodies: usize) -> Plots {
        Plots {
            energy: envelopes(),
            drift: Envelope::new(),
            h_norm: Envelope::new(),
            p: envelopes(),
            contact_fz: Vec::new(),
            total_fz: Envelope::new(),
            joint_m: (0..bodies).map(|_| Envelope::new()).collect(),
            com: envelopes(),
        }
    }

    /// Take in one sample whose relative energy drift is `drift`.
    pub(crate) fn update(&mut self, s: &Sample, drift: f64) {
        let t = s.t;
        let mut total = Vector3::zeros();
        for (i, c) in s.contacts.iter().enumerate() {
            self.contact_fz[i].push(t, c.force.z);
            total += c.force;
        }
        self.total_fz.push(t, total.z);
        let jm = s.joint_moments;
        for (i, env) in self.joint_m.iter_mut().enumerate() {
            let m = Vector3::new(jm[3 * i + 3], jm[3 * i + 4], jm[3 * i + 5]).norm();
            env.push(t, m);
        }
        let e = s.energy;
        for (env, v) in self
            .energy
            .iter_mut()
            .zip([e.kinetic, e.potential, e.elastic, e.total])
        {
            env.push(t, v);
        }
        self.drift.push(t, drift);
        self.h_norm.push(t, s.angular_momentum.norm());
        for (env, v) in self.p.iter_mut().zip(s.linear_momentum.iter()) {
            env.push(t, *v);
        }
        for (env, v) in self.com.iter_mut().zip(s.mass_center.iter()) {
            env.push(t, *v);
        }
    }
}

fn envelopes<const N: usize>() -> [Envelope; N] {
    std::array::from_fn(|_| Envelope::new())
}
