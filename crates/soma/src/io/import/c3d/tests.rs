//! soma's C3D reader: the real files of ezc3d's test set (values known from ezc3d, checked in
//! crates/soma/tests/peer_c3d.rs), and small files built here by hand for the three processor
//! types, the force platform types and bad input.

use super::*;
use crate::markers::LabAxes;

fn real(name: &str) -> C3dFile {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/ezc3d-testFiles")
        .join(name);
    load_c3d_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_ezc3d_test_file_reads() {
    // (file, frames, markers, analog channels, analog rate, platforms read, first frame)
    for (f, frames, markers, analogs, rate, plates, first) in [
        ("BTS.c3d", 675, 22, 44, 1000.0, 6, 1),
        ("C3DRotationExample.c3d", 340, 0, 0, 0.0, 0, 1),
        ("FP_Type1.c3d", 634, 22, 24, 200.0, 2, 1),
        ("FP_Type3.c3d", 2, 34, 16, 1000.0, 2, 1166),
        ("Kistler.c3d", 3969, 0, 16, 600.0, 2, 1),
        ("Optotrak.c3d", 29, 54, 0, 0.0, 0, 1),
        ("Qualisys.c3d", 340, 55, 69, 2000.0, 2, 705),
        ("Vicon.c3d", 580, 51, 38, 2000.0, 0, 1),
        ("read_NOTworking2.c3d", 670, 23, 0, 0.0, 0, 1),
    ] {
        let c = real(f);
        assert_eq!(c.markers.positions.len(), frames, "{f}");
        assert_eq!(c.markers.labels.len(), markers, "{f}");
        assert_eq!(c.analogs.channels.len(), analogs, "{f}");
        if analogs > 0 {
            assert_eq!(c.analogs.rate_hz, rate, "{f}");
            assert_eq!(c.analogs.len(), frames * c.analogs.samples_per_frame, "{f}");
        }
        assert_eq!(c.platforms.len(), plates, "{f}: {:?}", c.warnings);
        assert_eq!(c.markers.first_frame, first, "{f}");
        let t0 = (first - 1) as f64 / c.markers.rate_hz;
        assert!((c.markers.time(0) - t0).abs() < 1e-12, "{f}");
    }
    // Optotrak: 1149 frames announced, 29 written (the file ends after them, exactly).
    let o = real("Optotrak.c3d");
    assert!(o
        .warnings
        .iter()
        .any(|w| w.contains("ends after 29 whole frames")));
    // read_NOTworking2: DEC, integer data.
    let d = real("read_NOTworking2.c3d");
    assert_eq!((d.processor, d.integer_data), (Processor::Dec, true));
    assert_eq!(d.markers.rate_hz, 25.0);
    // Qualisys: 7 gait events, on the file's time origin (frame 705 at 200 Hz is 3.52 s).
    let q = real("Qualisys.c3d");
    assert_eq!(q.events.len(), 7);
    assert_eq!(q.events[0].label, "LHS");
    assert!((q.events[0].time_s - 3.59).abs() < 1e-6);
    assert!((q.markers.start_time_s - 3.52).abs() < 1e-12);
    assert!(q.events.iter().all(|e| e.time_s >= q.markers.start_time_s));
    // Its ground reactions: two plates, on the analog time base.
    let g = ground_reactions(&q, &LabAxes::Z_UP).unwrap();
    assert_eq!(g.plates.len(), 2);
    assert_eq!(g.time_s.len(), q.analogs.len());
    assert!((g.time_s[0] - 3.52).abs() < 1e-12);
    assert!((g.time_s[1] - g.time_s[0] - 1.0 / 2000.0).abs() < 1e-12);
    // The subject is pushed up (Qualisys: Z up): the vertical reaction is positive, up to
    // about the body weight (808 N at its largest, as ezc3d gives), never much below 0.
    let fz = g.plates[0]
        .force
        .iter()
        .map(|f| f.z)
        .fold(f64::MIN, f64::max);
    assert!((fz - 808.4).abs() < 0.1, "{fz}");
    let low = g.plates[0]
        .force
        .iter()
        .map(|f| f.z)
        .fold(f64::MAX, f64::min);
    assert!(low > -10.0, "{low}");
    // Vicon: an empty FORCE_PLATFORM group (USED 0): no platforms, no fault.
    let v = real("Vicon.c3d");
    assert_eq!(v.platform_fault, None);
    let e = ground_reactions(&v, &LabAxes::Z_UP).unwrap_err();
    assert!(e.message.contains("no force platforms"), "{e}");
}

// ---- Files built by hand ----

/// A parameter: group, name, type, dimensions, data (already in the file's byte order).
type Param = (&'static str, &'static str, i8, Vec<u8>, Vec<u8>);

/// A C3D file's bytes, built: the processor's byte order and floats.
struct Build {
    proc: Processor,
    params: Vec<Param>,
}

impl Build {
    fn u16(&self, v: u16) -> [u8; 2] {
        match self.proc {
            Processor::Mips => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        }
    }

    fn f32(&self, v: f32) -> [u8; 4] {
        match self.proc {
            Processor::Intel => v.to_le_bytes(),
            Processor::Mips => v.to_be_bytes(),
            Processor::Dec => {
                let a = (v * 4.0).to_le_bytes();
                [a[2], a[3], a[0], a[1]]
            }
        }
    }

    fn ints(&self, v: &[i16]) -> Vec<u8> {
        v.iter().flat_map(|&x| self.u16(x as u16)).collect()
    }

    fn floats(&self, v: &[f32]) -> Vec<u8> {
        v.iter().flat_map(|&x| self.f32(x)).collect()
    }

    fn int(&mut self, g: &'static str, n: &'static str, v: &[i16], dims: &[u8]) {
        let d = self.ints(v);
        self.params.push((g, n, 2, dims.to_vec(), d));
    }

    fn float(&mut self, g: &'static str, n: &'static str, v: &[f32], dims: &[u8]) {
        let d = self.floats(v);
        self.params.push((g, n, 4, dims.to_vec(), d));
    }

    fn text(&mut self, g: &'static str, n: &'static str, v: &[&str], width: u8) {
        let mut d = Vec::new();
        for s in v {
            let mut b = s.as_bytes().to_vec();
            b.resize(usize::from(width), b' ');
            d.extend(b);
        }
        self.params.push((g, n, -1, vec![width, v.len() as u8], d));
    }

    /// The file: `header` (markers, analog samples per frame, first frame, last frame, scale,
    /// samples per channel, rate) and the data section's bytes.
    fn file(&self, header: (u16, u16, u16, u16, f32, u16, f32), data: &[u8]) -> Vec<u8> {
        let groups = ["POINT", "ANALOG", "FORCE_PLATFORM", "EVENT"];
        let mut section = vec![1u8, 0x50, 0, 0];
        for (i, g) in groups.iter().enumerate() {
            section.extend([g.len() as u8, (-(i as i8 + 1)) as u8]);
            section.extend(g.as_bytes());
            section.extend(self.u16(3));
            section.push(0);
        }
        for (g, n, kind, dims, d) in &self.params {
            let id = groups.iter().position(|x| x == g).unwrap() as u8 + 1;
            section.extend([n.len() as u8, id]);
            section.extend(n.as_bytes());
            section.extend(self.u16((2 + 2 + dims.len() + d.len() + 1) as u16));
            section.extend([*kind as u8, dims.len() as u8]);
            section.extend(dims);
            section.extend(d);
            section.push(0);
        }
        section.extend([0, 0]);
        let blocks = section.len().div_ceil(512);
        section.resize(512 * blocks, 0);
        section[2] = blocks as u8;
        section[3] = match self.proc {
            Processor::Intel => 84,
            Processor::Dec => 85,
            Processor::Mips => 86,
        };
        let (markers, analog, first, last, scale, per_channel, rate) = header;
        let mut h = vec![2u8, 0x50];
        for w in [markers, analog, first, last, 0] {
            h.extend(self.u16(w));
        }
        h.extend(self.f32(scale));
        h.extend(self.u16(2 + blocks as u16));
        h.extend(self.u16(per_channel));
        h.extend(self.f32(rate));
        h.resize(512, 0);
        h.extend(section);
        h.extend(data);
        h
    }
}

/// Two markers (the second missing in frame 2), two analog channels at 2 samples per frame,
/// 3 frames from frame 11 at 100 Hz, float data; one event. Analog channel c, sample k:
/// raw 10 c + k, OFFSET 1 and 2, SCALE 0.5 and 2, GEN_SCALE 3.
fn float_file(proc: Processor) -> Vec<u8> {
    let mut b = Build {
        proc,
        params: Vec::new(),
    };
    b.int("POINT", "USED", &[2], &[]);
    b.int("POINT", "FRAMES", &[3], &[]);
    b.float("POINT", "SCALE", &[-0.1], &[]);
    b.float("POINT", "RATE", &[100.0], &[]);
    b.text("POINT", "LABELS", &["HEEL", "TOE"], 4);
    b.text("POINT", "UNITS", &["mm"], 2);
    b.int("ANALOG", "USED", &[2], &[]);
    b.float("ANALOG", "RATE", &[200.0], &[]);
    b.float("ANALOG", "GEN_SCALE", &[3.0], &[]);
    b.float("ANALOG", "SCALE", &[0.5, 2.0], &[2]);
    b.int("ANALOG", "OFFSET", &[1, 2], &[2]);
    b.text("ANALOG", "LABELS", &["Fz1", "EMG"], 3);
    b.text("ANALOG", "UNITS", &["N", "V"], 1);
    b.int("EVENT", "USED", &[1], &[]);
    b.text("EVENT", "LABELS", &["Foot Strike"], 11);
    b.text("EVENT", "CONTEXTS", &["Left"], 4);
    b.float("EVENT", "TIMES", &[0.0, 0.105], &[2, 1]);
    let mut data = Vec::new();
    for f in 0..3 {
        let ff = f as f32;
        data.extend(b.floats(&[100.0 + ff, 200.0, 300.0, 0.0]));
        let residual = if f == 1 { -1.0 } else { 2.0 };
        data.extend(b.floats(&[1.0, 2.0, 3.0, residual]));
        for k in 0..2 {
            let s = (2 * f + k) as f32;
            data.extend(b.floats(&[s, 10.0 + s]));
        }
    }
    b.file((2, 4, 11, 13, -0.1, 2, 100.0), &data)
}

#[test]
fn intel_dec_and_mips_files_read_the_same() {
    for proc in [Processor::Intel, Processor::Dec, Processor::Mips] {
        let c = parse_c3d_file(&float_file(proc), "f.c3d").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.processor, proc);
        assert!(c.warnings.is_empty(), "{proc:?}: {:?}", c.warnings);
        let m = &c.markers;
        assert_eq!(m.labels, ["HEEL", "TOE"]);
        assert_eq!(
            (m.first_frame, m.positions.len(), m.rate_hz),
            (11, 3, 100.0)
        );
        assert!((m.start_time_s - 0.1).abs() < 1e-15 && (m.time(2) - 0.12).abs() < 1e-15);
        // mm to m; 101 mm and 300 mm are exact in f32.
        assert_eq!(m.positions[1][0], Some(Vector3::new(0.101, 0.2, 0.3)));
        assert_eq!(m.positions[1][1], None);
        assert!(m.positions[2][1].is_some());
        let a = &c.analogs;
        assert_eq!((a.rate_hz, a.samples_per_frame, a.len()), (200.0, 2, 6));
        assert_eq!(a.channels[0].label, "Fz1");
        assert_eq!(a.channels[1].units, "V");
        // (raw − offset) × scale × gen_scale: sample 3 of channel 0: (3 − 1) × 0.5 × 3.
        assert_eq!(a.channels[0].values[3], 3.0);
        assert_eq!(a.channels[1].values[3], (13.0 - 2.0) * 2.0 * 3.0);
        assert!((c.analog_time(3) - (0.1 + 3.0 / 200.0)).abs() < 1e-15);
        assert_eq!(c.events.len(), 1);
        let e = &c.events[0];
        assert_eq!(
            (e.label.as_str(), e.context.as_str()),
            ("Foot Strike", "Left")
        );
        assert!((e.time_s - 0.105).abs() < 1e-7);
    }
}

#[test]
fn dec_float_conversion_matches_hand_values() {
    // VAX F 1.0: sign 0, exponent 129, mantissa 0: the words 0x4080 and 0x0000.
    assert_eq!(Processor::Dec.f32(&[0x80, 0x40, 0, 0]), 1.0);
    assert_eq!(Processor::Dec.f32(&[0x80, 0xc0, 0, 0]), -1.0);
    // 0.5: exponent 128; 3.0: exponent 130, mantissa 0x400000.
    assert_eq!(Processor::Dec.f32(&[0x00, 0x40, 0, 0]), 0.5);
    assert_eq!(Processor::Dec.f32(&[0x40, 0x41, 0, 0]), 3.0);
    // Exponent 0: zero, or with the sign the reserved operand (NaN).
    assert_eq!(Processor::Dec.f32(&[0, 0, 0x12, 0x34]), 0.0);
    assert!(Processor::Dec.f32(&[0, 0x80, 0, 0]).is_nan());
}

#[test]
fn integer_data_is_scaled_and_residual_marks_missing() {
    let mut b = Build {
        proc: Processor::Intel,
        params: Vec::new(),
    };
    b.int("POINT", "USED", &[1], &[]);
    b.float("POINT", "SCALE", &[0.5], &[]);
    b.float("POINT", "RATE", &[50.0], &[]);
    b.text("POINT", "UNITS", &["cm"], 2);
    b.text("ANALOG", "FORMAT", &["UNSIGNED"], 8);
    b.int("ANALOG", "USED", &[1], &[]);
    b.float("ANALOG", "RATE", &[50.0], &[]);
    let data = b.ints(&[10, -20, 30, 0, 1, 2, 3, -1, -32768, 0, 0, 0, -2, -2]);
    // Frame: x y z residual, then one analog sample (unsigned: 0xffff is 65535).
    let mut data = data;
    data.truncate(2 * 10);
    data.splice(8..8, b.ints(&[-1]));
    data.splice(18..18, b.ints(&[7]));
    let c = parse_c3d_file(&b.file((1, 1, 1, 2, 0.5, 1, 50.0), &data), "i.c3d").unwrap();
    assert!(c.integer_data);
    assert_eq!(
        c.markers.positions[0][0],
        Some(Vector3::new(0.05, -0.1, 0.15))
    );
    assert_eq!(c.markers.positions[1][0], None);
    assert_eq!(c.analogs.channels[0].values, [65535.0, 7.0]);
    assert_eq!(c.analogs.channels[0].label, "A001");
    assert!(c.warnings.iter().any(|w| w.contains("taken as 1 and 0")));
}

#[test]
fn nan_markers_are_missing_and_truncated_data_is_an_error() {
    let mut bytes = float_file(Processor::Intel);
    let data_at = bytes.len() - 3 * (32 + 16);
    bytes[data_at..data_at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let c = parse_c3d_file(&bytes, "n.c3d").unwrap();
    assert_eq!(c.markers.positions[0][0], None);
    // Cut inside the last frame: an error, not fewer frames.
    let e = parse_c3d_file(&bytes[..bytes.len() - 5], "t.c3d").unwrap_err();
    assert!(e.message.contains("truncated file?"), "{e}");
    // The analog layout the data section does not hold: 200 channels announced.
    let mut b = Build {
        proc: Processor::Intel,
        params: Vec::new(),
    };
    b.int("POINT", "USED", &[0], &[]);
    b.int("ANALOG", "USED", &[200], &[]);
    let e = parse_c3d_file(
        &b.file((0, 200, 1, 1000, -1.0, 1, 100.0), &[0; 64]),
        "a.c3d",
    )
    .unwrap_err();
    assert!(e.message.contains("1000 frames of 800 bytes"), "{e}");
    // ANALOG:USED that disagrees with the header's samples per frame.
    let e = parse_c3d_file(&b.file((0, 4, 1, 1, -1.0, 1, 100.0), &[0; 64]), "a.c3d").unwrap_err();
    assert!(e.message.contains("not ANALOG:USED 200 times"), "{e}");
}

/// A plate of type `t` with corners (±200 mm, ±300 mm, 0) so that its axes are the lab's,
/// ORIGIN (0, 0, 50) mm, and one frame of one sample: channels `ch`; `extra` adds parameters.
fn plate_file(t: i16, ch: &[f32], extra: impl Fn(&mut Build)) -> Vec<u8> {
    let mut b = Build {
        proc: Processor::Intel,
        params: Vec::new(),
    };
    let n = ch.len() as i16;
    b.int("POINT", "USED", &[0], &[]);
    b.float("POINT", "RATE", &[100.0], &[]);
    b.text("POINT", "UNITS", &["mm"], 2);
    b.int("ANALOG", "USED", &[n], &[]);
    b.float("ANALOG", "RATE", &[100.0], &[]);
    b.int("FORCE_PLATFORM", "USED", &[1], &[]);
    b.int("FORCE_PLATFORM", "TYPE", &[t], &[1]);
    let channels: Vec<i16> = (1..=n).collect();
    b.int("FORCE_PLATFORM", "CHANNEL", &channels, &[n as u8, 1]);
    b.float(
        "FORCE_PLATFORM",
        "CORNERS",
        &[
            200.0, 300.0, 0.0, -200.0, 300.0, 0.0, -200.0, -300.0, 0.0, 200.0, -300.0, 0.0,
        ],
        &[3, 4, 1],
    );
    b.float("FORCE_PLATFORM", "ORIGIN", &[0.0, 0.0, 50.0], &[3, 1]);
    extra(&mut b);
    let data = b.floats(ch);
    b.file((0, n as u16, 1, 1, -1.0, 1, 100.0), &data)
}

fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
    (a - b).amax() < 1e-9
}

#[test]
fn type_2_plate_by_hand() {
    // F = (10, 0, 500) N, M at the sensor (5, -20, 1) N m = (5000, -20000, 1000) N mm.
    // o = (0, 0, -0.05) m: M_centre = M + F × o = (5, -19.5, 1); P = (-My/Fz, Mx/Fz, 0) =
    // (0.039, 0.01, 0) m; T = M_centre + F × P = (0, 0, 1 + 0.1) N m.
    let c = parse_c3d_file(
        &plate_file(2, &[10.0, 0.0, 500.0, 5000.0, -20000.0, 1000.0], |_| {}),
        "p.c3d",
    )
    .unwrap();
    let l = c.platform_loads(0).unwrap();
    assert!(close(l.force[0], Vector3::new(10.0, 0.0, 500.0)));
    assert!(close(l.moment[0], Vector3::new(5.0, -19.5, 1.0)));
    assert!(close(l.cop[0], Vector3::new(0.039, 0.01, 0.0)));
    assert!(close(l.free_moment[0], Vector3::new(0.0, 0.0, 1.1)));
    // On the subject, in soma's R (the file Z up, X forward): F, the reaction, as is.
    let g = ground_reactions(&c, &LabAxes::Z_UP).unwrap();
    assert_eq!(g.plates[0].name, "1");
    assert!(close(g.plates[0].force[0], Vector3::new(10.0, 0.0, 500.0)));
    assert!(close(g.plates[0].cop[0], Vector3::new(0.039, 0.01, 0.0)));
    assert!(close(
        g.plates[0].free_moment[0],
        Vector3::new(0.0, 0.0, 1.1)
    ));
    // The file Y up, X forward (OpenSim's axes): R's Z is the file's Y.
    let g = ground_reactions(&c, &LabAxes::OPENSIM).unwrap();
    assert!(close(g.plates[0].cop[0], Vector3::new(0.039, 0.0, 0.01)));
}

#[test]
fn type_4_plate_applies_its_calibration_matrix() {
    // CAL_MATRIX = identity + 1 at (row 0, column 1), stored column by column (index 6):
    // Fx = ch0 + ch1.
    let mut cal = [0.0f32; 36];
    for i in 0..6 {
        cal[7 * i] = 1.0;
    }
    cal[6] = 1.0;
    let ch = [10.0, 4.0, 500.0, 0.0, 0.0, 0.0];
    let c = parse_c3d_file(
        &plate_file(4, &ch, |b| {
            b.float("FORCE_PLATFORM", "CAL_MATRIX", &cal, &[6, 6, 1])
        }),
        "p.c3d",
    )
    .unwrap();
    let l = c.platform_loads(0).unwrap();
    assert!(close(l.force[0], Vector3::new(14.0, 4.0, 500.0)));
    // A CAL_MATRIX of the wrong size: the platform is not read, the file is.
    let c = parse_c3d_file(
        &plate_file(4, &ch, |b| {
            b.float("FORCE_PLATFORM", "CAL_MATRIX", &cal[..30], &[6, 5, 1])
        }),
        "p.c3d",
    )
    .unwrap();
    assert!(c.platforms.is_empty());
    assert!(
        c.warnings
            .iter()
            .any(|w| w
                .contains("force platform 1: FORCE_PLATFORM:CAL_MATRIX has dimensions [6, 5, 1]")),
        "{:?}",
        c.warnings
    );
    let e = ground_reactions(&c, &LabAxes::Z_UP).unwrap_err();
    assert!(
        e.message.contains("none of the file's force platforms"),
        "{e}"
    );
}

#[test]
fn type_1_plate_by_hand() {
    // Fx Fy Fz, COP x y (mm, from the centre), Tz (N mm).
    let c = parse_c3d_file(
        &plate_file(1, &[1.0, 2.0, 300.0, 10.0, -20.0, 500.0], |_| {}),
        "p.c3d",
    )
    .unwrap();
    let l = c.platform_loads(0).unwrap();
    assert!(close(l.force[0], Vector3::new(1.0, 2.0, 300.0)));
    assert!(close(l.cop[0], Vector3::new(0.01, -0.02, 0.0)));
    assert!(close(l.free_moment[0], Vector3::new(0.0, 0.0, 0.5)));
}

#[test]
fn bad_platform_parameters_leave_the_platform_out() {
    let ch = [10.0, 0.0, 500.0, 0.0, 0.0, 0.0];
    // A CHANNEL past ANALOG:USED (6 channels).
    let c = parse_c3d_file(
        &plate_file(2, &ch, |b| {
            b.int("FORCE_PLATFORM", "CHANNEL", &[1, 2, 3, 4, 5, 9], &[6, 1])
        }),
        "p.c3d",
    )
    .unwrap();
    assert!(c.platforms.is_empty());
    assert!(
        c.warnings
            .iter()
            .any(|w| w
                .contains("FORCE_PLATFORM:CHANNEL 9 is not an analog channel (ANALOG:USED is 6)")),
        "{:?}",
        c.warnings
    );
    // NaN corners; corners on a line; type 5.
    for (extra, says) in [
        (
            [
                f32::NAN,
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                2.0,
                0.0,
                0.0,
                3.0,
                0.0,
                0.0,
            ],
            "not finite",
        ),
        (
            [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 3.0, 0.0, 0.0],
            "do not span a plane",
        ),
    ] {
        let c = parse_c3d_file(
            &plate_file(2, &ch, |b| {
                b.float("FORCE_PLATFORM", "CORNERS", &extra, &[3, 4, 1])
            }),
            "p.c3d",
        )
        .unwrap();
        assert!(c.platforms.is_empty());
        assert!(
            c.warnings.iter().any(|w| w.contains(says)),
            "{:?}",
            c.warnings
        );
    }
    let c = parse_c3d_file(&plate_file(5, &ch, |_| {}), "p.c3d").unwrap();
    assert!(c.warnings.iter().any(|w| w.contains("type 5 is not read")));
    // USED 1 without CORNERS at all: the group is not read.
    let mut b = Build {
        proc: Processor::Intel,
        params: Vec::new(),
    };
    b.int("POINT", "USED", &[0], &[]);
    b.int("ANALOG", "USED", &[1], &[]);
    b.int("FORCE_PLATFORM", "USED", &[1], &[]);
    let c = parse_c3d_file(&b.file((0, 1, 1, 1, -1.0, 1, 100.0), &[0; 4]), "p.c3d").unwrap();
    let why = c.platform_fault.clone().unwrap();
    assert!(why.contains("no numeric FORCE_PLATFORM:TYPE"), "{why}");
    let e = ground_reactions(&c, &LabAxes::Z_UP).unwrap_err();
    assert!(e.message.contains("cannot be read"), "{e}");
}
