//! Map exports: .npy and .vti round trips, byte layout, XML shape, and failure modes.

mod common;

use std::path::Path;
use std::time::Instant;

use common::file_names;
use deltaspace_map::export::{
    read_npy, read_vti, write_npy, write_vti, ArrayData, GridFrame, NamedArray, OwnedArray,
};

/// Unequal axes, so a swapped axis order cannot pass.
const DIMS: [usize; 3] = [5, 4, 3];
const COUNT: usize = 5 * 4 * 3;

/// One array of each dtype over the test grid.
struct Samples {
    u8s: Vec<u8>,
    u16s: Vec<u16>,
    f32s: Vec<f32>,
}

impl Samples {
    fn new() -> Self {
        // Ordinary values plus the edge cases a byte copy must keep bit for bit.
        let nan_with_payload = f32::from_bits(0x7fc0_1234);
        let special = [
            -0.0,
            f32::MIN_POSITIVE / 4.0,
            f32::MAX,
            f32::INFINITY,
            nan_with_payload,
        ];
        Samples {
            u8s: (0..COUNT).map(|i| (i * 37 % 256) as u8).collect(),
            u16s: (0..COUNT).map(|i| (i * 4099 % 65536) as u16).collect(),
            f32s: (0..COUNT)
                .map(|i| special.get(i).copied().unwrap_or(i as f32 * 0.1 - 2.5))
                .collect(),
        }
    }

    fn arrays(&self) -> [ArrayData<'_>; 3] {
        [
            ArrayData::U8(&self.u8s),
            ArrayData::U16(&self.u16s),
            ArrayData::F32(&self.f32s),
        ]
    }

    fn named(&self) -> [NamedArray<'_>; 3] {
        let [a, b, c] = self.arrays();
        [named("class", a), named("reasons", b), named("lci 1/κ", c)]
    }
}

/// Exact comparison, NaN payloads included.
fn assert_same(read: &OwnedArray, written: ArrayData) {
    match (read, written) {
        (OwnedArray::U8(a), ArrayData::U8(b)) => assert_eq!(a.as_slice(), b),
        (OwnedArray::U16(a), ArrayData::U16(b)) => assert_eq!(a.as_slice(), b),
        (OwnedArray::F32(a), ArrayData::F32(b)) => {
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b));
        }
        (read, written) => panic!("dtype changed: wrote {written:?}, read {read:?}"),
    }
}

fn named<'a>(name: &'a str, data: ArrayData<'a>) -> NamedArray<'a> {
    NamedArray { name, data }
}

/// Runs a Python script with `args` if python3 can import `module`; None (with a note) if not.
fn python_with(module: &str, script: &str, args: &[&Path]) -> Option<String> {
    let probe = std::process::Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .output();
    if !probe.is_ok_and(|out| out.status.success()) {
        eprintln!("note: python3 cannot import {module}; skipping the {module} load check");
        return None;
    }
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn frame() -> GridFrame {
    GridFrame {
        dims: DIMS,
        origin: [-180.5, -0.125, 250.0],
        spacing: [2.5, 0.1, 1.0 / 3.0],
    }
}

#[test]
fn npy_round_trips_every_dtype() {
    let dir = tempfile::tempdir().unwrap();
    let samples = Samples::new();
    // Every dtype into the same path: each write replaces the last one whole.
    let path = dir.path().join("map.npy");
    for (data, descr) in samples.arrays().into_iter().zip(["|u1", "<u2", "<f4"]) {
        write_npy(&path, DIMS, &data).unwrap();
        let read = read_npy(&path).unwrap();
        assert_eq!(read.shape, vec![3, 4, 5], "{descr}: shape is (nz, ny, nx)");
        assert_eq!(read.dtype, descr);
        assert_same(&read.data, data);
    }
    assert_eq!(file_names(dir.path()), ["map.npy"]); // no .partial left behind
}

#[test]
fn npy_header_is_aligned_version_1() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.npy");
    let values = Samples::new().f32s;
    write_npy(&path, DIMS, &ArrayData::F32(&values)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    assert_eq!(&bytes[6..8], &[1, 0], "format version 1.0");
    let header_len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let data_start = 10 + header_len;
    assert_eq!(data_start % 64, 0, "data starts on a 64-byte boundary");
    let header = std::str::from_utf8(&bytes[10..data_start]).unwrap();
    assert!(header.ends_with('\n'), "{header:?}");
    let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4, 5), }";
    assert_eq!(header.trim_end(), dict);
    assert_eq!(bytes.len(), data_start + COUNT * 4);
    assert_eq!(&bytes[data_start..data_start + 4], &values[0].to_le_bytes());
    let last = &bytes[bytes.len() - 4..];
    assert_eq!(last, &values[COUNT - 1].to_le_bytes());
}

/// Sample (x, y, z) of the test grid, x fastest.
fn index(x: usize, y: usize, z: usize) -> usize {
    x + DIMS[0] * (y + DIMS[1] * z)
}

#[test]
fn npy_loads_in_numpy() {
    let dir = tempfile::tempdir().unwrap();
    let Samples { u16s, f32s, .. } = Samples::new();
    let (a, b) = (dir.path().join("a.npy"), dir.path().join("b.npy"));
    write_npy(&a, DIMS, &ArrayData::U16(&u16s)).unwrap();
    write_npy(&b, DIMS, &ArrayData::F32(&f32s)).unwrap();
    let script = "import numpy, sys\n\
        a = numpy.load(sys.argv[1]); b = numpy.load(sys.argv[2])\n\
        print(a.shape, a.dtype, b.dtype, a[2, 1, 3], a[0, 0, 1], repr(float(b[1, 3, 4])))";
    let Some(out) = python_with("numpy", script, &[&a, &b]) else {
        return;
    };
    // a[z, y, x] is sample (x, y, z).
    let expected = format!(
        "(3, 4, 5) uint16 float32 {} {} {:?}",
        u16s[index(3, 1, 2)],
        u16s[index(1, 0, 0)],
        f64::from(f32s[index(4, 3, 1)])
    );
    assert_eq!(out, expected);
}

/// VTK's own reader (the one ParaView uses), where the Python `vtk` package is installed.
#[test]
fn vti_loads_in_vtk() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.vti");
    let samples = Samples::new();
    write_vti(&path, &frame(), &samples.named()).unwrap();
    let script = "import sys, vtk\n\
        r = vtk.vtkXMLImageDataReader(); r.SetFileName(sys.argv[1]); r.Update()\n\
        img = r.GetOutput(); pd = img.GetPointData()\n\
        arrays = [pd.GetArray(i) for i in range(pd.GetNumberOfArrays())]\n\
        print(*img.GetDimensions(), *map(repr, img.GetOrigin() + img.GetSpacing()),\n\
              pd.GetScalars().GetName(), *(a.GetName() for a in arrays),\n\
              *(a.GetDataTypeAsString() for a in arrays),\n\
              *(repr(a.GetTuple1(i)) for a in arrays for i in (0, 7, 48)))";
    let Some(out) = python_with("vtk", script, &[&path]) else {
        return;
    };
    let f = frame();
    let mut expected: Vec<String> = ["5", "4", "3"].map(String::from).to_vec();
    expected.extend(f.origin.iter().chain(&f.spacing).map(|v| format!("{v:?}")));
    let types = "class class reasons lci 1/κ unsigned char unsigned short float";
    expected.extend(types.split(' ').map(String::from));
    let Samples { u8s, u16s, f32s } = &samples;
    let picks = |value: &dyn Fn(usize) -> f64| [0, 7, 48].map(|i| format!("{:?}", value(i)));
    expected.extend(picks(&|i| f64::from(u8s[i])));
    expected.extend(picks(&|i| f64::from(u16s[i])));
    expected.extend(picks(&|i| f64::from(f32s[i])));
    assert_eq!(out, expected.join(" "));
}

#[test]
fn vti_round_trips_every_dtype() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.vti");
    let samples = Samples::new();
    let arrays = samples.named();
    write_vti(&path, &frame(), &arrays).unwrap();
    let (read_frame, read_arrays) = read_vti(&path).unwrap();
    assert_eq!(read_frame, frame(), "origin and spacing survive exactly");
    assert_eq!(read_arrays.len(), arrays.len());
    for (array, (name, read)) in arrays.iter().zip(&read_arrays) {
        assert_eq!(name, array.name);
        assert_same(read, array.data);
    }
    assert_eq!(file_names(dir.path()), ["map.vti"]); // no .partial left behind
}

/// Checks well-formedness (prolog, quoted unique attributes, balanced tags, no text) and
/// returns the open tags in order plus the names still open at the end.
type Element = (String, Vec<(String, String)>);
fn parse_xml_part(xml: &str, mut open: Vec<String>) -> (Vec<Element>, Vec<String>) {
    let mut elements = Vec::new();
    let mut rest = xml;
    loop {
        let next = rest.find('<').unwrap_or(rest.len());
        let text = &rest[..next];
        assert!(text.trim().is_empty(), "stray text {text:?}");
        if next == rest.len() {
            return (elements, open);
        }
        let end = rest[next..].find('>').expect("unclosed tag") + next;
        let tag = &rest[next + 1..end];
        rest = &rest[end + 1..];
        if let Some(closed) = tag.strip_prefix('/') {
            let top = open.pop();
            assert_eq!(top.as_deref(), Some(closed), "mismatched close tag");
            continue;
        }
        if tag.starts_with('?') {
            assert_eq!(tag, "?xml version=\"1.0\"?");
            assert!(elements.is_empty() && open.is_empty(), "prolog comes first");
            continue;
        }
        let self_closing = tag.ends_with('/');
        let mut words = tag.trim_end_matches('/').splitn(2, ' ');
        let name = words.next().unwrap().to_string();
        assert!(name.chars().all(|c| c.is_ascii_alphanumeric()), "{name}");
        let mut attrs: Vec<(String, String)> = Vec::new();
        let mut text = words.next().unwrap_or("").trim();
        while !text.is_empty() {
            let (key, value) = text.split_once("=\"").expect("key=\"value\"");
            let (value, after) = value.split_once('"').expect("closing quote");
            assert!(!value.contains(['<', '&']), "raw markup in {key}={value:?}");
            assert!(attrs.iter().all(|(k, _)| k != key), "duplicate {key}");
            attrs.push((key.trim().to_string(), value.to_string()));
            text = after.trim_start();
        }
        if !self_closing {
            open.push(name.clone());
        }
        elements.push((name, attrs));
    }
}

#[test]
fn vti_header_is_the_xml_paraview_expects() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.vti");
    let Samples { u8s, f32s, .. } = Samples::new();
    let arrays = [
        ("reachable", ArrayData::U8(&u8s)),
        ("lci", ArrayData::F32(&f32s)),
    ];
    let arrays = arrays.map(|(name, data)| named(name, data));
    write_vti(&path, &frame(), &arrays).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let tag = bytes.windows(marker.len()).position(|w| w == marker);
    let underscore = tag.unwrap() + marker.len() + 4;
    assert_eq!(&bytes[underscore - 4..=underscore], b"\n   _");
    let header = std::str::from_utf8(&bytes[..underscore]).unwrap();
    let (elements, open) = parse_xml_part(header, Vec::new());
    assert_eq!(open, ["VTKFile", "AppendedData"]);
    let lines: Vec<String> = elements
        .iter()
        .map(|(name, attrs)| {
            let attrs: Vec<String> = attrs.iter().map(|(k, v)| format!(" {k}={v:?}")).collect();
            format!("{name}{}", attrs.concat())
        })
        .collect();
    let expected = r#"VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64"
ImageData WholeExtent="0 4 0 3 0 2" Origin="-180.5 -0.125 250" Spacing="2.5 0.1 0.3333333333333333"
Piece Extent="0 4 0 3 0 2"
PointData Scalars="reachable"
DataArray type="UInt8" Name="reachable" NumberOfComponents="1" format="appended" offset="0"
DataArray type="Float32" Name="lci" NumberOfComponents="1" format="appended" offset="68"
AppendedData encoding="raw""#;
    assert_eq!(lines.join("\n"), expected);

    // Each block: a UInt64 byte count at its offset (from after the '_'), then the samples.
    let data = &bytes[underscore + 1..];
    let mut end = 0;
    for ((_, attrs), size) in elements[4..6].iter().zip([1, 4]) {
        let offset: usize = attrs.last().unwrap().1.parse().unwrap();
        assert_eq!(offset, end, "blocks are contiguous");
        let count = u64::from_le_bytes(data[offset..offset + 8].try_into().unwrap());
        assert_eq!(count, (COUNT * size) as u64);
        end = offset + 8 + COUNT * size;
    }
    assert_eq!(&data[8..8 + COUNT], u8s.as_slice());
    let tail = std::str::from_utf8(&data[end..]).unwrap();
    let (_, open) = parse_xml_part(tail, open);
    assert!(open.is_empty(), "unclosed {open:?}");
}

#[test]
fn length_mismatch_is_an_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let short = vec![0f32; COUNT - 1];
    let npy = dir.path().join("short.npy");
    let err = write_npy(&npy, DIMS, &ArrayData::F32(&short)).unwrap_err();
    let message = err.to_string();
    assert!(message.contains("59 samples"), "{message}");
    assert!(message.contains("needs 60"), "{message}");
    let vti = dir.path().join("short.vti");
    let good = Samples::new().u8s;
    let arrays = [
        ("ok", ArrayData::U8(&good)),
        ("sigma_min", ArrayData::F32(&short)),
    ];
    let arrays = arrays.map(|(name, data)| named(name, data));
    let message = write_vti(&vti, &frame(), &arrays).unwrap_err().to_string();
    for part in ["sigma_min", "59", "60", "5×4×3"] {
        assert!(message.contains(part), "{part} missing from: {message}");
    }
    assert_eq!(file_names(dir.path()), Vec::<String>::new());
}

#[test]
fn bad_names_and_frames_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.vti");
    let data = Samples::new().u8s;
    for name in "a<b|say \"hi\"|a&b|it's|| padded|tab\there|line\nbreak".split('|') {
        let err = write_vti(&path, &frame(), &[named(name, ArrayData::U8(&data))]).unwrap_err();
        assert!(err.to_string().contains("array name"), "{name:?}: {err}");
    }
    let twice = [named("x", ArrayData::U8(&data)); 2];
    let duplicate = write_vti(&path, &frame(), &twice);
    assert!(duplicate.is_err(), "duplicate names");
    assert!(write_vti(&path, &frame(), &[]).is_err(), "no arrays");
    let one = [named("x", ArrayData::U8(&data))];
    let mut flat = frame();
    flat.spacing[1] = 0.0;
    assert!(write_vti(&path, &flat, &one).is_err(), "zero spacing");
    let mut nan = frame();
    nan.origin[0] = f64::NAN;
    assert!(write_vti(&path, &nan, &one).is_err(), "NaN origin");
    let zero_dim = write_npy(&path, [0, 4, 3], &ArrayData::U8(&[]));
    assert!(zero_dim.is_err(), "zero dim");
    assert!(file_names(dir.path()).is_empty());
}

#[test]
fn unwritable_targets_fail_and_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let data = Samples::new().u8s;
    let one = [named("x", ArrayData::U8(&data))];
    let missing = dir.path().join("no-such-dir");
    assert!(write_npy(&missing.join("a.npy"), DIMS, &ArrayData::U8(&data)).is_err());
    assert!(write_vti(&missing.join("a.vti"), &frame(), &one).is_err());
    assert!(!missing.exists());
    // A regular file where the folder should be.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, b"").unwrap();
    let err = write_npy(&blocker.join("a.npy"), DIMS, &ArrayData::U8(&data)).unwrap_err();
    assert!(err.to_string().contains("a.npy"), "names the file: {err}");
    assert_eq!(file_names(dir.path()), ["blocker"]);
}

#[test]
fn a_256_cubed_f32_map_exports_and_reads_back() {
    let dims = [256, 256, 256];
    let values: Vec<f32> = (0..256 * 256 * 256).map(|i| i as f32).collect();
    let dir = tempfile::tempdir().unwrap();
    let npy = dir.path().join("big.npy");
    let vti = dir.path().join("big.vti");
    let started = Instant::now();
    write_npy(&npy, dims, &ArrayData::F32(&values)).unwrap();
    let npy_s = started.elapsed().as_secs_f64();
    let mut big = frame();
    big.dims = dims;
    let started = Instant::now();
    write_vti(&vti, &big, &[named("v", ArrayData::F32(&values))]).unwrap();
    let vti_s = started.elapsed().as_secs_f64();
    eprintln!("256³ f32 (64 MiB): write_npy {npy_s:.3} s, write_vti {vti_s:.3} s");
    assert_same(&read_npy(&npy).unwrap().data, ArrayData::F32(&values));
    let (frame, arrays) = read_vti(&vti).unwrap();
    assert_eq!(frame, big);
    assert_same(&arrays[0].1, ArrayData::F32(&values));
}
