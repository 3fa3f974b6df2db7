//! A clip's time line: the root path (speed and turning integrated into position, heading
//! and arc length) and the gait phase (step rate integrated into cycles), sampled finely
//! from a few seconds before the clip to a few seconds after it, so footsteps taken before
//! the first frame or after the last are planned like any other.

use super::math::forward_left;
use glam::DVec3;

/// Samples per output frame: the path is integrated at 10 × the frame rate.
pub(crate) const SUB: usize = 10;
/// Seconds of path planned before the first frame and after the last.
pub(crate) const PAD: f64 = 3.0;

/// What drives one clip: functions of time (seconds from the first frame).
pub(crate) struct Drive<'a> {
    /// Forward speed of the path, m/s.
    pub speed: &'a dyn Fn(f64) -> f64,
    /// Turning rate, rad/s (positive turns left).
    pub turn: &'a dyn Fn(f64) -> f64,
    /// Gait phase rate, strides (cycles) per second; 0 while standing.
    pub rate: &'a dyn Fn(f64) -> f64,
    /// Heading at t = 0, radians (0 = +z).
    pub heading0: f64,
    /// Gait phase at t = 0 (left heel strikes at whole cycles, the right at halves).
    pub phase0: f64,
}

#[derive(Debug, Clone)]
pub(crate) struct Timeline {
    pub fps: f64,
    pub frames: usize,
    dt: f64,
    /// Sample index of frame 0.
    first: usize,
    t0: f64,
    pub arc: Vec<f64>,
    pub pos: Vec<DVec3>,
    pub heading: Vec<f64>,
    pub speed: Vec<f64>,
    pub turn: Vec<f64>,
    pub phase: Vec<f64>,
}

impl Timeline {
    pub(crate) fn new(drive: &Drive, fps: f64, frames: usize) -> Timeline {
        let dt = 1.0 / (fps * SUB as f64);
        let first = (PAD / dt).round() as usize;
        let n = first * 2 + (frames.max(1) - 1) * SUB + 1;
        let t0 = -(first as f64) * dt;
        let time = |i: usize| t0 + i as f64 * dt;
        let speed: Vec<f64> = (0..n).map(|i| (drive.speed)(time(i))).collect();
        let turn: Vec<f64> = (0..n).map(|i| (drive.turn)(time(i))).collect();
        let rate: Vec<f64> = (0..n).map(|i| (drive.rate)(time(i))).collect();
        // Trapezoidal integration from the first sample, then shifted so frame 0 holds the
        // given heading and phase, arc length 0 and the origin.
        let integrate = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
            let mut out = Vec::with_capacity(n);
            let mut acc = 0.0;
            out.push(0.0);
            for i in 1..n {
                acc += 0.5 * (f(i - 1) + f(i)) * dt;
                out.push(acc);
            }
            out
        };
        let mut heading = integrate(&|i| turn[i]);
        let h0 = heading[first];
        heading.iter_mut().for_each(|h| *h += drive.heading0 - h0);
        let mut phase = integrate(&|i| rate[i]);
        let p0 = phase[first];
        phase.iter_mut().for_each(|p| *p += drive.phase0 - p0);
        let mut arc = integrate(&|i| speed[i]);
        let a0 = arc[first];
        arc.iter_mut().for_each(|a| *a -= a0);
        let vel = |i: usize| forward_left(heading[i]).0 * speed[i];
        let mut pos = Vec::with_capacity(n);
        let mut p = DVec3::ZERO;
        pos.push(p);
        for i in 1..n {
            p += (vel(i - 1) + vel(i)) * (0.5 * dt);
            pos.push(p);
        }
        let o = pos[first];
        pos.iter_mut().for_each(|q| *q -= o);
        Timeline {
            fps,
            frames,
            dt,
            first,
            t0,
            arc,
            pos,
            heading,
            speed,
            turn,
            phase,
        }
    }

    /// Sample index of frame `f`.
    pub(crate) fn frame_sample(&self, f: isize) -> usize {
        (self.first as isize + f * SUB as isize) as usize
    }

    /// Fractional sample position of time `t`, clamped to the planned span.
    fn at(&self, t: f64) -> (usize, usize, f64) {
        let u = ((t - self.t0) / self.dt).clamp(0.0, (self.arc.len() - 1) as f64);
        let i = u.floor() as usize;
        let j = (i + 1).min(self.arc.len() - 1);
        (i, j, u - i as f64)
    }

    pub(crate) fn pos_at(&self, t: f64) -> DVec3 {
        let (i, j, w) = self.at(t);
        self.pos[i].lerp(self.pos[j], w)
    }

    pub(crate) fn heading_at(&self, t: f64) -> f64 {
        let (i, j, w) = self.at(t);
        self.heading[i] + (self.heading[j] - self.heading[i]) * w
    }

    pub(crate) fn speed_at(&self, t: f64) -> f64 {
        let (i, j, w) = self.at(t);
        self.speed[i] + (self.speed[j] - self.speed[i]) * w
    }

    /// The first time the phase reaches `phi` (phase never decreases), clamped to the span.
    pub(crate) fn time_of_phase(&self, phi: f64) -> f64 {
        let n = self.phase.len();
        if phi <= self.phase[0] {
            return self.t0;
        }
        if phi >= self.phase[n - 1] {
            return self.t0 + (n - 1) as f64 * self.dt;
        }
        let j = self.phase.partition_point(|&p| p < phi).max(1);
        let (a, b) = (self.phase[j - 1], self.phase[j]);
        let w = if b > a { (phi - a) / (b - a) } else { 0.0 };
        self.t0 + ((j - 1) as f64 + w) * self.dt
    }

    /// Phase range covered by the planned span.
    pub(crate) fn phase_span(&self) -> (f64, f64) {
        (self.phase[0], self.phase[self.phase.len() - 1])
    }

    /// Time of the last sample.
    pub(crate) fn end_time(&self) -> f64 {
        self.t0 + (self.arc.len() - 1) as f64 * self.dt
    }
}
