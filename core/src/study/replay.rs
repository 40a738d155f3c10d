//! Recordings of runs for the page's study replay: a [`Recorder`] takes a frame of a
//! run every [`FRAME_DT_S`] (the detectors' poses, the tether's nodes and the grains
//! that moved more than [`MOVE_M`] since they were last written, quantised), a
//! [`Replay`] packs the frames of a comparison's runs with their samples and marks
//! into one versioned little-endian file, and a [`Player`] rebuilds any frame of it
//! for the views.
//!
//! Grain positions are written as offsets from the grain's position at the start,
//! in steps of [`QUANTUM_M`]; a grain is written again once its quantised position
//! has moved more than [`MOVE_M`] from the one last written, so a frame lists only
//! the grains in motion, and a player applies the frames in order.

use crate::params::WallName;
use crate::study::marks::{Mark, MarkKind};
use crate::world::World;
use glam::DVec3;

/// Simulated time between frames (s): ten frames per simulated second.
pub const FRAME_DT_S: f64 = 0.1;
/// The step of the grains' quantised offsets (m): 0.25 mm.
pub const QUANTUM_M: f64 = 2.5e-4;
/// A grain is written again when it moved more than this (m) since it was last
/// written: 2 mm, a tenth of a full-scale grain.
pub const MOVE_M: f64 = 2e-3;
/// The version of the file layout that this build writes: 2 adds each frame's
/// grain–rod contacts per rod. A reader takes it and version 1 (whose frames read
/// as having none), and refuses any other.
pub const REPLAY_VERSION: u32 = 2;
/// The oldest version a reader takes.
const OLDEST_VERSION: u32 = 1;
/// The first bytes of a replay file.
pub const MAGIC: &[u8; 8] = b"TDREPLAY";
/// The first bytes of a recorder's state (a shard's recording so far).
pub const RECORDER_MAGIC: &[u8; 8] = b"TDRECORD";

/// One grain in a frame: its index (in the run; in a [`Replay`], its slot among
/// the drawn grains), its offset from its start in steps of [`QUANTUM_M`], and its
/// speed (mm/s, saturating at 255: the page's speed shading tops out at 100 mm/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moved {
    /// The grain.
    pub grain: u32,
    /// Offset from its start, in quanta.
    pub offset: [i16; 3],
    /// Speed (mm/s), at most 255.
    pub speed_mm_s: u8,
}

/// One recorded moment of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Simulated time (s).
    pub t_s: f64,
    /// The detectors: centres of a and b (m), their attitudes as quaternions
    /// (w, x, y, z), and their radii (m); 16 values (empty without detectors).
    pub detectors: Vec<f64>,
    /// The tether's nodes, x, y, z each (m); empty when untethered.
    pub tether: Vec<f32>,
    /// Grains touching each rod of the tether (0 for a rod off the soil); empty
    /// when untethered, or in a recording of version 1.
    pub touching: Vec<u16>,
    /// The grains written in this frame.
    pub moved: Vec<Moved>,
}

/// The detectors of `w` as a frame lists them.
pub fn detector_values(w: &World) -> Vec<f64> {
    let d = w.detectors();
    let mut out = Vec::with_capacity(16);
    for b in d {
        out.extend_from_slice(&b.position().to_array());
    }
    for b in d {
        let q = b.pose.real;
        out.extend_from_slice(&[q.w, q.x, q.y, q.z]);
    }
    for b in d {
        out.push(b.radius);
    }
    out
}

/// Takes the frames of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Recorder {
    /// Each grain's position at the start (m).
    pub start: Vec<[f32; 3]>,
    /// Each grain's radius (m).
    pub radius: Vec<f32>,
    /// The frames so far.
    pub frames: Vec<Frame>,
    /// Each grain's offset as last written (quanta).
    last: Vec<[i16; 3]>,
}

/// The quantised offset of `p` from `start`, saturating at the i16 range (±8 m).
fn quantise(p: DVec3, start: [f32; 3]) -> [i16; 3] {
    let q = |x: f64, s: f32| {
        let v = ((x - s as f64) / QUANTUM_M).round();
        v.clamp(i16::MIN as f64, i16::MAX as f64) as i16
    };
    [q(p.x, start[0]), q(p.y, start[1]), q(p.z, start[2])]
}

impl Recorder {
    /// A recorder of the run of `w` from its present state, which becomes the start.
    pub fn new(w: &World) -> Recorder {
        let g = w.grains();
        let start = g.pos.iter().map(|p| p.as_vec3().to_array()).collect();
        Recorder {
            start,
            radius: g.radius.iter().map(|&r| r as f32).collect(),
            frames: Vec::new(),
            last: vec![[0; 3]; g.len()],
        }
    }

    /// The steps between frames at time step `dt` (s): at most [`FRAME_DT_S`] apart.
    pub fn every_steps(dt: f64) -> u64 {
        ((FRAME_DT_S / dt).floor() as u64).max(1)
    }

    /// Whether `w` is at a frame's time (its step a multiple of the frames' steps)
    /// with no frame taken there yet.
    pub fn due(&self, w: &World) -> bool {
        w.steps() % Self::every_steps(w.dt()) == 0
            && self.frames.last().is_none_or(|f| f.t_s < w.time_s())
    }

    /// Takes a frame of `w`: the detectors, the tether and the grains that moved
    /// more than [`MOVE_M`] since they were last written (every grain off its start
    /// in the first frame).
    pub fn record(&mut self, w: &World) {
        let g = w.grains();
        let limit = (MOVE_M / QUANTUM_M) as i32;
        let first = self.frames.is_empty();
        let mut moved = Vec::new();
        for i in 0..g.len().min(self.start.len()) {
            let q = quantise(g.pos[i], self.start[i]);
            let l = self.last[i];
            let far = (0..3).any(|k| (q[k] as i32 - l[k] as i32).abs() > limit);
            if far || (first && q != [0; 3]) {
                self.last[i] = q;
                let speed = (g.vel[i].length() * 1e3).round().clamp(0.0, u8::MAX as f64);
                moved.push(Moved {
                    grain: i as u32,
                    offset: q,
                    speed_mm_s: speed as u8,
                });
            }
        }
        self.frames.push(Frame {
            t_s: w.time_s(),
            detectors: detector_values(w),
            tether: w.tether().map_or_else(Vec::new, |t| {
                t.pos.iter().flat_map(|p| p.as_vec3().to_array()).collect()
            }),
            touching: w.tether().map_or_else(Vec::new, |t| t.rod_touching.clone()),
            moved,
        });
    }

    /// Takes the run's last frame, unless there is one at its time already.
    pub fn finish(&mut self, w: &World) {
        if self.frames.last().is_none_or(|f| f.t_s < w.time_s()) {
            self.record(w);
        }
    }

    /// Keeps the frames up to time `t_s` (s), as a run resumed from a checkpoint
    /// there needs.
    pub fn truncate_to(&mut self, t_s: f64) {
        self.frames.retain(|f| f.t_s <= t_s + 1e-9);
        self.last = vec![[0; 3]; self.start.len()];
        for f in &self.frames {
            for m in &f.moved {
                self.last[m.grain as usize] = m.offset;
            }
        }
    }

    /// The recorder's state as bytes (its start, radii and frames).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Bytes::default();
        b.raw(RECORDER_MAGIC);
        b.u32(REPLAY_VERSION);
        b.u32(self.start.len() as u32);
        for (p, r) in self.start.iter().zip(&self.radius) {
            p.iter().for_each(|&x| b.f32(x));
            b.f32(*r);
        }
        b.frames(&self.frames);
        b.0
    }

    /// A recorder from [`Recorder::to_bytes`]'s bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Recorder, String> {
        let mut r = Reader::new(bytes);
        r.magic(RECORDER_MAGIC, "a recording in progress")?;
        let n = r.u32()? as usize;
        let cap = n.min(1 << 20);
        let (mut start, mut radius) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
        for _ in 0..n {
            start.push([r.f32()?, r.f32()?, r.f32()?]);
            radius.push(r.f32()?);
        }
        let frames = r.frames(n)?;
        r.end()?;
        let mut rec = Recorder {
            start,
            radius,
            frames,
            last: Vec::new(),
        };
        rec.truncate_to(f64::INFINITY);
        Ok(rec)
    }
}

/// One run of a replay.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRun {
    /// The operating condition (1 to 6).
    pub oc: u8,
    /// Whether its detectors are tethered.
    pub tethered: bool,
    /// Its samples as the run's CSV text (header and rows, every sample field).
    pub samples_csv: String,
    /// Its marked moments.
    pub marks: Vec<Mark>,
    /// Its frames; each grain is a slot of the replay's drawn grains.
    pub frames: Vec<Frame>,
}

/// A comparison's runs recorded for the page: the drawn grains (those near the bed's
/// surface at the start and every grain that moves in either run), and each run's
/// frames, samples and marks.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    /// What it is, for the page's label.
    pub label: String,
    /// Grains in the runs.
    pub grain_total: u32,
    /// The groove: length x, width z, bed depth (m).
    pub groove_m: [f64; 3],
    /// The grains' nominal diameter (m).
    pub grain_diameter_m: f64,
    /// Each drawn grain's index in the runs.
    pub drawn: Vec<u32>,
    /// Each drawn grain's start: x, y, z (m) and radius (m).
    pub start: Vec<[f32; 4]>,
    /// The runs.
    pub runs: Vec<ReplayRun>,
}

/// What [`Replay::pack`] takes of one run.
pub struct RunRecording<'a> {
    /// The operating condition.
    pub oc: u8,
    /// Whether its detectors are tethered.
    pub tethered: bool,
    /// Its samples' CSV text.
    pub samples_csv: String,
    /// Its marked moments.
    pub marks: Vec<Mark>,
    /// Its recorder, at the run's end.
    pub recorder: &'a Recorder,
}

impl Replay {
    /// Packs runs recorded on one bed: the drawn grains are those whose start lies
    /// within `surface_depth_m` (m) of the bed's surface (the 95th percentile of the
    /// grains' tops), and every grain that moves in a frame.
    pub fn pack(
        label: &str,
        groove_m: [f64; 3],
        grain_diameter_m: f64,
        surface_depth_m: f64,
        runs: &[RunRecording],
    ) -> Result<Replay, String> {
        let first = runs
            .first()
            .ok_or("a replay needs at least one run")?
            .recorder;
        let n = first.start.len();
        if runs.iter().any(|r| r.recorder.start != first.start) {
            return Err("the runs of a replay must start on the same bed".into());
        }
        let mut tops: Vec<f32> = (0..n)
            .map(|i| first.start[i][1] + first.radius[i])
            .collect();
        tops.sort_by(f32::total_cmp);
        let surface = tops.get(n * 95 / 100).copied().unwrap_or(0.0) as f64;
        let mut drawn: Vec<bool> = (0..n)
            .map(|i| (first.start[i][1] + first.radius[i]) as f64 >= surface - surface_depth_m)
            .collect();
        for r in runs {
            for f in &r.recorder.frames {
                for m in &f.moved {
                    drawn[m.grain as usize] = true;
                }
            }
        }
        let mut slot = vec![u32::MAX; n];
        let mut list = Vec::new();
        for (i, d) in drawn.iter().enumerate() {
            if *d {
                slot[i] = list.len() as u32;
                list.push(i as u32);
            }
        }
        let start = list
            .iter()
            .map(|&i| {
                let (p, r) = (first.start[i as usize], first.radius[i as usize]);
                [p[0], p[1], p[2], r]
            })
            .collect();
        let runs = runs
            .iter()
            .map(|r| ReplayRun {
                oc: r.oc,
                tethered: r.tethered,
                samples_csv: r.samples_csv.clone(),
                marks: r.marks.clone(),
                frames: r
                    .recorder
                    .frames
                    .iter()
                    .map(|f| Frame {
                        moved: f
                            .moved
                            .iter()
                            .map(|m| Moved {
                                grain: slot[m.grain as usize],
                                ..*m
                            })
                            .collect(),
                        ..f.clone()
                    })
                    .collect(),
            })
            .collect();
        Ok(Replay {
            label: label.into(),
            grain_total: n as u32,
            groove_m,
            grain_diameter_m,
            drawn: list,
            start,
            runs,
        })
    }

    /// The replay as the bytes of a file.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Bytes::default();
        b.raw(MAGIC);
        b.u32(REPLAY_VERSION);
        b.str(&self.label);
        b.u32(self.grain_total);
        self.groove_m.iter().for_each(|&x| b.f64(x));
        b.f64(self.grain_diameter_m);
        b.f64(FRAME_DT_S);
        b.f64(QUANTUM_M);
        b.u32(self.drawn.len() as u32);
        for (i, s) in self.drawn.iter().zip(&self.start) {
            b.u32(*i);
            s.iter().for_each(|&x| b.f32(x));
        }
        b.u32(self.runs.len() as u32);
        for r in &self.runs {
            b.u8(r.oc);
            b.u8(r.tethered as u8);
            b.str(&r.samples_csv);
            b.u32(r.marks.len() as u32);
            for m in &r.marks {
                b.mark(m);
            }
            b.frames(&r.frames);
        }
        b.0
    }

    /// A replay from a file's bytes; a file of another version or layout is refused,
    /// saying why.
    pub fn from_bytes(bytes: &[u8]) -> Result<Replay, String> {
        let mut r = Reader::new(bytes);
        r.magic(MAGIC, "a tetherdem replay")?;
        let label = r.str()?;
        let grain_total = r.u32()?;
        let groove_m = [r.f64()?, r.f64()?, r.f64()?];
        let grain_diameter_m = r.f64()?;
        let (dt, quantum) = (r.f64()?, r.f64()?);
        if dt != FRAME_DT_S || quantum != QUANTUM_M {
            return Err(format!(
                "replay frames every {dt} s with a quantum of {quantum} m; this build reads {FRAME_DT_S} s and {QUANTUM_M} m"
            ));
        }
        let n = r.u32()? as usize;
        let cap = n.min(1 << 20);
        let (mut drawn, mut start) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
        for _ in 0..n {
            drawn.push(r.u32()?);
            start.push([r.f32()?, r.f32()?, r.f32()?, r.f32()?]);
        }
        let runs_n = r.u32()? as usize;
        let mut runs = Vec::with_capacity(runs_n.min(16));
        for _ in 0..runs_n {
            let oc = r.u8()?;
            let tethered = r.u8()? != 0;
            let samples_csv = r.str()?;
            let marks_n = r.u32()? as usize;
            let mut marks = Vec::with_capacity(marks_n.min(4096));
            for _ in 0..marks_n {
                marks.push(r.mark()?);
            }
            let frames = r.frames(n)?;
            runs.push(ReplayRun {
                oc,
                tethered,
                samples_csv,
                marks,
                frames,
            });
        }
        r.end()?;
        Ok(Replay {
            label,
            grain_total,
            groove_m,
            grain_diameter_m,
            drawn,
            start,
            runs,
        })
    }
}

/// Rebuilds the frames of a replay's runs for the views.
#[derive(Clone, Debug)]
pub struct Player {
    /// The replay.
    pub replay: Replay,
    /// Per run, where its grains are.
    state: Vec<PlayState>,
}

/// Where one run's grains are in a [`Player`]: the frame (None: before the first),
/// and each drawn grain's offset (quanta) and speed (mm/s) there.
#[derive(Clone, Debug)]
struct PlayState {
    at: Option<usize>,
    offset: Vec<[i16; 3]>,
    speed: Vec<u8>,
}

/// Floats per grain in [`Player::grain_frame`]: x, y, z, radius (m) and speed (m/s).
pub const GRAIN_STRIDE: usize = 5;

impl Player {
    /// A player of `replay`, every run before its first frame.
    pub fn new(replay: Replay) -> Player {
        let n = replay.drawn.len();
        let state = replay
            .runs
            .iter()
            .map(|_| PlayState {
                at: None,
                offset: vec![[0; 3]; n],
                speed: vec![0; n],
            })
            .collect();
        Player { replay, state }
    }

    /// Brings run `run`'s grains to frame `k`: forward from where they are, or
    /// from the start when `k` lies before.
    fn seek(&mut self, run: usize, k: usize) {
        let frames = &self.replay.runs[run].frames;
        let k = k.min(frames.len().saturating_sub(1));
        let PlayState { at, offset, speed } = &mut self.state[run];
        let from = match *at {
            Some(a) if a <= k => a + 1,
            _ => {
                offset.iter_mut().for_each(|o| *o = [0; 3]);
                0
            }
        };
        speed.iter_mut().for_each(|s| *s = 0);
        for (j, f) in frames.iter().enumerate().take(k + 1).skip(from) {
            for m in &f.moved {
                offset[m.grain as usize] = m.offset;
                if j == k {
                    speed[m.grain as usize] = m.speed_mm_s;
                }
            }
        }
        *at = Some(k);
    }

    /// The drawn grains of run `run` at frame `k`, [`GRAIN_STRIDE`] floats each;
    /// a grain's speed is the one written in that frame (zero for a grain not in it).
    pub fn grain_frame(&mut self, run: usize, k: usize) -> Vec<f32> {
        self.seek(run, k);
        let PlayState { offset, speed, .. } = &self.state[run];
        let q = QUANTUM_M as f32;
        let mut out = Vec::with_capacity(self.replay.start.len() * GRAIN_STRIDE);
        for (i, s) in self.replay.start.iter().enumerate() {
            let o = offset[i];
            out.extend_from_slice(&[
                s[0] + o[0] as f32 * q,
                s[1] + o[1] as f32 * q,
                s[2] + o[2] as f32 * q,
                s[3],
                speed[i] as f32 * 1e-3,
            ]);
        }
        out
    }
}

/// A little-endian byte writer.
#[derive(Default)]
struct Bytes(Vec<u8>);

impl Bytes {
    fn raw(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u16(&mut self, x: u16) {
        self.raw(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.raw(&x.to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.raw(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.raw(&x.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.raw(s.as_bytes());
    }
    /// Frames, each grain as the step from the one before in the frame (a varint),
    /// its offset as the step from the offset last written for it (three i8, or the
    /// escape −128 and the whole offset as three i16) and its speed (a u8).
    fn frames(&mut self, frames: &[Frame]) {
        let grains = frames
            .iter()
            .flat_map(|f| &f.moved)
            .map(|m| m.grain as usize + 1);
        let mut last = vec![[0i16; 3]; grains.max().unwrap_or(0)];
        self.u32(frames.len() as u32);
        for f in frames {
            self.f64(f.t_s);
            self.u32(f.detectors.len() as u32);
            f.detectors.iter().for_each(|&x| self.f64(x));
            self.u32(f.tether.len() as u32);
            f.tether.iter().for_each(|&x| self.f32(x));
            self.u32(f.touching.len() as u32);
            f.touching.iter().for_each(|&x| self.u16(x));
            self.u32(f.moved.len() as u32);
            let mut prev = 0u32;
            for m in &f.moved {
                self.varint(m.grain.wrapping_sub(prev));
                prev = m.grain;
                let l = std::mem::replace(&mut last[m.grain as usize], m.offset);
                let d = [0, 1, 2].map(|k| m.offset[k] as i32 - l[k] as i32);
                if d.iter().all(|x| (-127..=127).contains(x)) {
                    d.iter().for_each(|&x| self.u8(x as i8 as u8));
                } else {
                    self.u8(i8::MIN as u8);
                    m.offset.iter().for_each(|&o| self.u16(o as u16));
                }
                self.u8(m.speed_mm_s);
            }
        }
    }
    fn varint(&mut self, mut x: u32) {
        while x >= 0x80 {
            self.u8((x as u8) | 0x80);
            x >>= 7;
        }
        self.u8(x as u8);
    }
    fn mark(&mut self, m: &Mark) {
        self.u8(match m.kind {
            MarkKind::Touchdown => 0,
            MarkKind::HopTop => 1,
            MarkKind::Wall => 2,
            MarkKind::Taut => 3,
            MarkKind::PeakForce => 4,
            MarkKind::TetherSoil => 5,
        });
        self.u8(m.detector.map_or(255, |d| d as u8));
        self.f64(m.t_s);
        m.pos_m.iter().for_each(|&x| self.f64(x));
        self.u8(m.wall.map_or(255, |w| w as u8));
        self.f64(m.value);
    }
}

/// Reads what [`Bytes`] wrote, every read checked against the end.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
    /// The layout's version, from the magic's header.
    version: u32,
}

impl<'a> Reader<'a> {
    fn new(b: &'a [u8]) -> Reader<'a> {
        Reader {
            b,
            at: 0,
            version: REPLAY_VERSION,
        }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| format!("the file ends early (at byte {})", self.b.len()))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn magic(&mut self, magic: &[u8; 8], what: &str) -> Result<(), String> {
        if self.take(8).ok() != Some(&magic[..]) {
            return Err(format!("not {what} (its first bytes are not {magic:?})"));
        }
        let v = self.u32()?;
        if !(OLDEST_VERSION..=REPLAY_VERSION).contains(&v) {
            return Err(format!(
                "{what} of version {v}; this build reads versions {OLDEST_VERSION} to {REPLAY_VERSION}"
            ));
        }
        self.version = v;
        Ok(())
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn f32(&mut self) -> Result<f32, String> {
        Ok(f32::from_le_bytes(self.array()?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array()?))
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|e| format!("a text field: {e}"))
    }
    /// Frames (as [`Bytes::frames`] wrote them) whose grains are below `grains`.
    fn frames(&mut self, grains: usize) -> Result<Vec<Frame>, String> {
        let n = self.u32()? as usize;
        let mut last = vec![[0i16; 3]; grains];
        let mut out = Vec::with_capacity(n.min(1 << 16));
        for _ in 0..n {
            let t_s = self.f64()?;
            let k = self.u32()? as usize;
            let detectors = (0..k).map(|_| self.f64()).collect::<Result<_, _>>()?;
            let k = self.u32()? as usize;
            let tether = (0..k).map(|_| self.f32()).collect::<Result<_, _>>()?;
            let touching = if self.version >= 2 {
                let k = self.u32()? as usize;
                (0..k).map(|_| self.u16()).collect::<Result<_, _>>()?
            } else {
                Vec::new()
            };
            let k = self.u32()? as usize;
            let mut moved = Vec::with_capacity(k.min(1 << 20));
            let mut grain = 0u32;
            for _ in 0..k {
                grain = grain.wrapping_add(self.varint()?);
                let g = grain as usize;
                if g >= grains {
                    return Err(format!(
                        "a frame at {t_s} s lists grain {grain} of {grains}"
                    ));
                }
                let first = self.u8()? as i8;
                let offset = if first == i8::MIN {
                    [self.u16()? as i16, self.u16()? as i16, self.u16()? as i16]
                } else {
                    let d = [first, self.u8()? as i8, self.u8()? as i8];
                    [0, 1, 2].map(|c| (last[g][c] as i32 + d[c] as i32) as i16)
                };
                last[g] = offset;
                moved.push(Moved {
                    grain,
                    offset,
                    speed_mm_s: self.u8()?,
                });
            }
            out.push(Frame {
                t_s,
                detectors,
                tether,
                touching,
                moved,
            });
        }
        Ok(out)
    }
    fn varint(&mut self) -> Result<u32, String> {
        let mut x = 0u32;
        for shift in (0..35).step_by(7) {
            let b = self.u8()?;
            x |= ((b & 0x7f) as u32) << shift;
            if b < 0x80 {
                return Ok(x);
            }
        }
        Err("a grain index runs over five bytes".into())
    }
    fn mark(&mut self) -> Result<Mark, String> {
        let kind = match self.u8()? {
            0 => MarkKind::Touchdown,
            1 => MarkKind::HopTop,
            2 => MarkKind::Wall,
            3 => MarkKind::Taut,
            4 => MarkKind::PeakForce,
            5 => MarkKind::TetherSoil,
            k => return Err(format!("unknown mark kind {k}")),
        };
        let detector = Some(self.u8()?).filter(|&d| d != 255).map(usize::from);
        let t_s = self.f64()?;
        let pos_m = [self.f64()?, self.f64()?, self.f64()?];
        let wall = match self.u8()? {
            255 => None,
            0 => Some(WallName::Floor),
            1 => Some(WallName::Rear),
            2 => Some(WallName::Front),
            3 => Some(WallName::Left),
            4 => Some(WallName::Right),
            w => return Err(format!("unknown wall {w}")),
        };
        Ok(Mark {
            kind,
            detector,
            t_s,
            pos_m,
            wall,
            value: self.f64()?,
        })
    }
    fn end(&self) -> Result<(), String> {
        if self.at != self.b.len() {
            return Err(format!(
                "{} bytes after the end of the recording",
                self.b.len() - self.at
            ));
        }
        Ok(())
    }
}
