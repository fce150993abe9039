//! The WIF reader against the drafts of weave spec 2.4 (checks 2 and 3 of its section
//! 11): each written out by hand, with the matrix a weaver reads from it.

use weft_bsdf::weave::{SatinFace, TwillDirection, WeaveMatrix};
use weft_fabric::{WifDraft, WifError, read_wif};

/// The spec's notation: lines separated by `|`.
fn lines(spec: &str) -> String {
    spec.split('|').collect::<Vec<_>>().join("\n") + "\n"
}

fn read(text: &str) -> WifDraft {
    read_wif(text.as_bytes(), "d.wif", true).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn clean(text: &str) -> WeaveMatrix {
    let d = read(text);
    assert!(d.warnings.is_empty(), "warnings {:?}\n{text}", d.warnings);
    d.matrix
}

fn fail(text: &str) -> WifError {
    match read_wif(text.as_bytes(), "d.wif", true) {
        Ok(d) => panic!("expected an error, got {:?}\n{text}", d.matrix),
        Err(e) => e,
    }
}

/// Draft (a); its lines, counted from 1: 11 [THREADING], 13 `2=2`, 14 [TIEUP],
/// 17 [TREADLING], 19 its `2=2`.
const PLAIN: &str = "[WIF]|Version=1.1|[WEAVING]|Shafts=2|Treadles=2|Rising Shed=true|[WARP]|Threads=2|[WEFT]|Threads=2|[THREADING]|1=1|2=2|[TIEUP]|1=1|2=2|[TREADLING]|1=1|2=2";

fn replace_line(text: &str, line: usize, with: Option<&str>) -> String {
    let mut l: Vec<&str> = text.lines().collect();
    match with {
        Some(w) => l[line - 1] = w,
        None => {
            l.remove(line - 1);
        }
    }
    l.join("\n") + "\n"
}

fn insert_line(text: &str, after: usize, what: &str) -> String {
    let mut l: Vec<&str> = text.lines().collect();
    l.insert(after, what);
    l.join("\n") + "\n"
}

#[test]
fn drafts_give_the_expected_matrices() {
    use TwillDirection::{S, Z};
    // (a)
    assert_eq!(clean(&lines(PLAIN)), WeaveMatrix::plain());
    // (b)
    let b = "[WIF]|Version=1.1|[WEAVING]|Shafts=3|Treadles=3|Rising Shed=true|[WARP]|Threads=3|[WEFT]|Threads=3|[THREADING]|1=1|2=2|3=3|[TIEUP]|1=1,2|2=2,3|3=3,1|[TREADLING]|1=1|2=2|3=3";
    let m = clean(&lines(b));
    assert_eq!(m.to_spec_string(), "101 / 110 / 011");
    assert_eq!(m, WeaveMatrix::twill(2, 1, Z).unwrap());
    // (c)
    let c = "[WIF]|Version=1.1|[WEAVING]|Shafts=4|Treadles=4|Rising Shed=true|[WARP]|Threads=4|[WEFT]|Threads=4|[THREADING]|1=4|2=3|3=2|4=1|[TIEUP]|1=1,2|2=2,3|3=3,4|4=4,1|[TREADLING]|1=1|2=2|3=3|4=4";
    assert_eq!(clean(&lines(c)), WeaveMatrix::twill(2, 2, S).unwrap());
    // (d)
    let d = "[WIF]|Version=1.1|[WEAVING]|Shafts=4|Treadles=0|Rising Shed=true|[WARP]|Threads=4|[WEFT]|Threads=4|[THREADING]|1=1|2=2|3=3|4=4|[LIFTPLAN]|1=1,2,3|2=2,3,4|3=3,4,1|4=4,1,2";
    let m = clean(&lines(d));
    assert_eq!(m.to_spec_string(), "1011 / 1101 / 1110 / 0111");
    assert_eq!(m, WeaveMatrix::twill(3, 1, Z).unwrap());
    // (e)
    let e = "[WIF]|Version=1.1|[WEAVING]|Shafts=5|Treadles=0|Rising Shed=no|[WARP]|Threads=5|[WEFT]|Threads=5|[THREADING]|1=1|2=2|3=3|4=4|5=5|[LIFTPLAN]|1=1|2=4|3=2|4=5|5=3";
    assert_eq!(
        clean(&lines(e)),
        WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap()
    );
}

/// (f): CR LF, a byte-order mark, a Latin-1 byte, private and ignored sections.
fn quirks() -> Vec<u8> {
    let text = "[WIF]|Version=1.1|Source Program=hand||[CONTENTS]|LIFTPLAN=true|TIEUP=yes||; a 2x2 basket with the quirks real files have|[TEXT]|Title=Panier \u{0} deux||[PixeLoom Data]|whatever=1,2,3||[weaving]|  shafts = 2|Treadles=3|Rising Shed = YES||[WARP]|Threads=4|Color=1|Units=centimeters|Spacing=0.212||[WEFT]|Threads=4|Color=3||[THREADING]|1=1 ; first end|2=1|3=2|4=2||[TIEUP]|1=1|2=2|3=0||[TREADLING]|1=1|2=1,3|3=2|4= 2||[COLOR PALETTE]|Entries=3|Range=0,255||[COLOR TABLE]|1=255,255,255|2=128,0,0|3=0,0,255||[WARP COLORS]|3=2|4=||[WEFT COLORS]|1=2|2=1";
    let mut bytes = vec![0xEF, 0xBB, 0xBF];
    for line in text.split('|') {
        for ch in line.chars() {
            bytes.push(if ch == '\u{0}' { 0xE0 } else { ch as u8 });
        }
        bytes.extend_from_slice(b"\r\n");
    }
    bytes
}

#[test]
fn the_quirks_file() {
    let d = read_wif(&quirks(), "q.wif", true).unwrap();
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    assert_eq!(d.matrix, WeaveMatrix::basket(2).unwrap());
    let [warp, weft] = d.colors.clone().unwrap();
    let white = Some([1.0, 1.0, 1.0]);
    let red = Some([128.0 / 255.0, 0.0, 0.0]);
    let blue = Some([0.0, 0.0, 1.0]);
    assert_eq!(warp, vec![white, white, red, white]);
    assert_eq!(weft, vec![red, white, blue, blue]);
    assert!((128.0f64 / 255.0 - 0.5019608).abs() < 1e-7);
    let linear = d.thread_colors().unwrap();
    assert!((linear.warp[2].unwrap().x - 0.2158605).abs() < 1e-6);
}

#[test]
fn fatal_errors_name_the_line() {
    let a = lines(PLAIN);
    let cases: Vec<(String, usize, &str)> = vec![
        (replace_line(&a, 1, None), 1, "no [WIF] section"),
        (
            replace_line(&a, 13, Some("2=5")),
            13,
            "shaft 5 out of range 1..2",
        ),
        (insert_line(&a, 19, "2=2"), 20, "appears twice"),
        (
            a.replace("[TIEUP]\n1=1\n2=2\n", ""),
            1,
            "no [LIFTPLAN], and not both [TIEUP] and [TREADLING]",
        ),
        (
            insert_line(&a, 15, "this is not a key"),
            16,
            "expected KEY=VALUE",
        ),
        (
            replace_line(&a, 6, Some("Rising Shed=maybe")),
            6,
            "Rising Shed must be a boolean",
        ),
        (
            insert_line(&a, 13, "[THREADING]"),
            14,
            "section [THREADING] appears twice",
        ),
        (
            replace_line(&a, 8, Some("Threads=0")),
            8,
            "Threads must be an integer >= 1",
        ),
    ];
    for (text, line, message) in cases {
        let e = fail(&text);
        assert_eq!(e.line, line, "{e}\n{text}");
        assert!(e.message.contains(message), "{e}");
        assert!(e.to_string().starts_with(&format!("d.wif:{line}: ")), "{e}");
    }
    // (f) with a colour index not in the table, and a table entry out of range.
    for (line, with, message) in [
        ("3=2", "3=7", "colour index 7 is not in [COLOR TABLE]"),
        (
            "2=128,0,0",
            "2=300,0,0",
            "expected three integers in 0..255",
        ),
    ] {
        // "3=2" is first the threading's end 3: the [WARP COLORS] one is the last "3=2".
        let bytes = quirks();
        let needle = format!("\r\n{line}\r\n");
        let pos = bytes
            .windows(needle.len())
            .rposition(|w| w == needle.as_bytes())
            .unwrap();
        let want_line = bytes[..pos + 2].iter().filter(|&&b| b == b'\n').count() + 1;
        let mut changed = bytes[..pos + 2].to_vec();
        changed.extend_from_slice(with.as_bytes());
        changed.extend_from_slice(&bytes[pos + 2 + line.len()..]);
        let e = read_wif(&changed, "q.wif", true).unwrap_err();
        assert_eq!(e.line, want_line, "{e}");
        assert!(e.message.contains(message), "{e}");
        // Without colours the colour sections are not validated.
        assert!(read_wif(&changed, "q.wif", false).is_ok());
    }
}

#[test]
fn warnings_do_not_stop_the_reading() {
    let a = lines(PLAIN);
    let d = read(&replace_line(&a, 2, Some("Version=1.2")));
    assert_eq!(d.matrix, WeaveMatrix::plain());
    assert_eq!(d.warnings.len(), 1);
    assert_eq!(d.warnings[0].line, Some(2));
    let d = read(&replace_line(&a, 6, None));
    assert_eq!(d.matrix, WeaveMatrix::plain());
    assert!(
        d.warnings[0].message.contains("Rising Shed"),
        "{:?}",
        d.warnings
    );
    let d = read(&replace_line(&a, 13, None));
    assert_eq!(d.matrix.to_spec_string(), "10 / 00");
    assert!(
        d.warnings.iter().any(|w| w.message.contains("on no shaft")),
        "{:?}",
        d.warnings
    );
}

/// The canonical draft of a matrix: straight threading, one treadle per pick (or a
/// liftplan), rising or sinking shed.
fn canonical(m: &WeaveMatrix, liftplan: bool, rising: bool) -> String {
    let (n1, n2) = (m.rows(), m.cols());
    let mut t = format!(
        "[WIF]\nVersion=1.1\n[WEAVING]\nShafts={n1}\nTreadles={}\nRising Shed={}\n[WARP]\nThreads={n1}\n[WEFT]\nThreads={n2}\n[THREADING]\n",
        if liftplan { 0 } else { n2 },
        if rising { "true" } else { "no" }
    );
    for e in 1..=n1 {
        t += &format!("{e}={e}\n");
    }
    let shafts = |p: usize| {
        (1..=n1)
            .filter(|&e| m.get(e - 1, p - 1) == rising)
            .map(|e| e.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    if liftplan {
        t += "[LIFTPLAN]\n";
        for p in 1..=n2 {
            t += &format!("{p}={}\n", shafts(p));
        }
    } else {
        t += "[TIEUP]\n";
        for p in 1..=n2 {
            t += &format!("{p}={}\n", shafts(p));
        }
        t += "[TREADLING]\n";
        for p in 1..=n2 {
            t += &format!("{p}={p}\n");
        }
    }
    t
}

#[test]
fn canonical_drafts_round_trip() {
    use TwillDirection::{S, Z};
    let mut all = vec![
        WeaveMatrix::plain(),
        WeaveMatrix::twill(2, 1, Z).unwrap(),
        WeaveMatrix::twill(2, 1, S).unwrap(),
        WeaveMatrix::twill(2, 2, Z).unwrap(),
        WeaveMatrix::twill(2, 2, S).unwrap(),
        WeaveMatrix::twill(3, 1, Z).unwrap(),
        WeaveMatrix::twill(1, 3, Z).unwrap(),
        WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap(),
        WeaveMatrix::satin(5, Some(2), SatinFace::Weft).unwrap(),
        WeaveMatrix::satin(8, Some(3), SatinFace::Warp).unwrap(),
        WeaveMatrix::basket(2).unwrap(),
    ];
    // A small seeded generator (xorshift64*): the crate has no random numbers of its own.
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next_below = |n: u32| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) % u64::from(n)) as u32
    };
    for _ in 0..20 {
        let (n1, n2) = (1 + next_below(40) as usize, 1 + next_below(40) as usize);
        let rows: Vec<Vec<bool>> = (0..n1)
            .map(|_| (0..n2).map(|_| next_below(2) == 1).collect())
            .collect();
        all.push(WeaveMatrix::from_rows(&rows, "random").unwrap());
    }
    for m in &all {
        for liftplan in [false, true] {
            for rising in [true, false] {
                let text = canonical(m, liftplan, rising);
                let d = read(&text);
                assert_eq!(&d.matrix, m, "liftplan {liftplan} rising {rising}\n{text}");
            }
        }
    }
}
