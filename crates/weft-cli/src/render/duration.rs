//! Durations on the command line (`--time`, `--preview-every`, `--checkpoint-every`).
//! [`parse_duration`] is a clap `value_parser`: an error is a message that clap prints
//! after its "invalid value" line, so it names the input and says what is accepted.

use std::time::Duration;

const NANOS_PER_SEC: u128 = 1_000_000_000;

/// The units of a duration, longest first: the order they must be written in.
const UNITS: [(&str, u128); 4] = [
    ("h", 3_600 * NANOS_PER_SEC),
    ("m", 60 * NANOS_PER_SEC),
    ("s", NANOS_PER_SEC),
    ("ms", 1_000_000),
];

/// What a duration looks like, for error messages.
const DURATION_FORMS: &str = "a duration is seconds (90) or numbers with the units h, m, s, ms \
     in that order (90s, 250ms, 30m, 2h, 1h30m, 1h30m15s, 1.5h)";

/// Parse a duration: a bare number of seconds (`90`, `2.5`), or one or more numbers each
/// followed by a unit, `h`, `m`, `s` or `ms`, in that order and each at most once
/// (`90s`, `250ms`, `30m`, `1h30m`, `1h30m15s`, `1.5h`; spaces between numbers and units
/// are allowed). Numbers are decimal, without sign or exponent; fractions are exact to the
/// nanosecond (finer digits are dropped). `0s` is a zero duration.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let fail = |why: String| format!("'{s}': {why}; {DURATION_FORMS}");
    let text = s.trim();
    if text.is_empty() {
        return Err(fail("the duration is empty".into()));
    }
    if text.starts_with('-') {
        return Err(fail("a duration cannot be negative".into()));
    }
    let word = text.trim_start_matches('+').to_ascii_lowercase();
    if ["nan", "inf", "infinity"].contains(&word.as_str()) {
        return Err(fail("a duration must be a finite number".into()));
    }
    let is_number = |c: char| c.is_ascii_digit() || c == '.';
    let nanos = if text.chars().all(is_number) {
        scaled(text, NANOS_PER_SEC).map_err(fail)?
    } else {
        let mut total: u128 = 0;
        let mut next_unit = 0;
        let mut rest = text;
        while !rest.is_empty() {
            let (number, after) = rest.split_at(rest.find(|c| !is_number(c)).unwrap_or(rest.len()));
            let after = after.trim_start();
            let unit_len = after
                .find(|c: char| !c.is_ascii_alphabetic())
                .unwrap_or(after.len());
            let (unit, after) = after.split_at(unit_len);
            if number.is_empty() {
                return Err(fail(if unit.is_empty() {
                    let c = after.chars().next().unwrap_or_default();
                    format!("unexpected character '{c}'")
                } else {
                    format!("the unit '{unit}' has no number before it")
                }));
            }
            if unit.is_empty() {
                return Err(fail(format!(
                    "the number '{number}' has no unit (a number alone is seconds only as the whole duration)"
                )));
            }
            let Some(i) = UNITS.iter().position(|(u, _)| *u == unit) else {
                return Err(fail(format!("unknown unit '{unit}'")));
            };
            if i < next_unit {
                return Err(fail(format!(
                    "the unit '{unit}' is out of order or repeated"
                )));
            }
            next_unit = i + 1;
            let part = scaled(number, UNITS[i].1).map_err(fail)?;
            total = total.checked_add(part).ok_or_else(|| fail(too_long()))?;
            rest = after.trim_start();
        }
        total
    };
    let secs = u64::try_from(nanos / NANOS_PER_SEC).map_err(|_| fail(too_long()))?;
    Ok(Duration::new(secs, (nanos % NANOS_PER_SEC) as u32))
}

fn too_long() -> String {
    format!("the duration is too long (at most {} seconds)", u64::MAX)
}

/// The decimal `number` (digits with at most one '.', at least one digit) times `unit`
/// nanoseconds, in whole nanoseconds.
fn scaled(number: &str, unit: u128) -> Result<u128, String> {
    let (whole, fraction) = number.split_once('.').unwrap_or((number, ""));
    if fraction.contains('.') || (whole.is_empty() && fraction.is_empty()) {
        return Err(format!("'{number}' is not a number"));
    }
    let mut n: u128 = 0;
    for d in whole.bytes() {
        n = n
            .checked_mul(10)
            .and_then(|n| n.checked_add(u128::from(d - b'0')))
            .ok_or_else(too_long)?;
    }
    let n = n.checked_mul(unit).ok_or_else(too_long)?;
    // 18 digits are finer than a nanosecond for every unit, and 10^18 * unit fits u128.
    let digits = &fraction.as_bytes()[..fraction.len().min(18)];
    let (mut f, mut scale): (u128, u128) = (0, 1);
    for d in digits {
        f = f * 10 + u128::from(d - b'0');
        scale *= 10;
    }
    n.checked_add(f * unit / scale).ok_or_else(too_long)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(s: &str) -> Duration {
        parse_duration(s).unwrap_or_else(|e| panic!("{s}: {e}"))
    }

    fn duration_error(s: &str) -> String {
        match parse_duration(s) {
            Ok(v) => panic!("{s} parsed as {v:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn durations_of_every_accepted_form() {
        let secs = Duration::from_secs;
        assert_eq!(d("90"), secs(90));
        assert_eq!(d("90s"), secs(90));
        assert_eq!(d("250ms"), Duration::from_millis(250));
        assert_eq!(d("30m"), secs(30 * 60));
        assert_eq!(d("2h"), secs(2 * 3600));
        assert_eq!(d("1h30m"), secs(5400));
        assert_eq!(d("1h30m15s"), secs(5415));
        assert_eq!(d("1.5h"), secs(5400));
        assert_eq!(d("0s"), Duration::ZERO);
        assert_eq!(d("0"), Duration::ZERO);
        // Fractions are exact, not rounded through a float.
        assert_eq!(d("2.5"), Duration::from_millis(2500));
        assert_eq!(d("0.1s"), Duration::from_millis(100));
        assert_eq!(d(".5m"), secs(30));
        assert_eq!(d("1.m"), secs(60));
        assert_eq!(d("0.000000001s"), Duration::from_nanos(1));
        assert_eq!(d("0.0000000019s"), Duration::from_nanos(1));
        assert_eq!(d("1.0000000000000000000001h"), secs(3600));
        assert_eq!(d("1h0.5ms"), secs(3600) + Duration::from_micros(500));
        assert_eq!(d("1s500ms"), Duration::from_millis(1500));
        // Spaces around the duration and between its parts.
        assert_eq!(d(" 1h 30m "), secs(5400));
        assert_eq!(d("1 h 30 m"), secs(5400));
        assert_eq!(d("007m"), secs(7 * 60));
        // The longest duration.
        assert_eq!(d(&u64::MAX.to_string()), secs(u64::MAX));
        assert_eq!(
            d(&format!("{}.999999999", u64::MAX)),
            Duration::new(u64::MAX, 999_999_999)
        );
    }

    #[test]
    fn bad_durations_are_refused_naming_the_input_and_the_forms() {
        for (s, why) in [
            ("", "the duration is empty"),
            ("   ", "the duration is empty"),
            ("-5s", "cannot be negative"),
            ("-1", "cannot be negative"),
            ("5d", "unknown unit 'd'"),
            ("10sec", "unknown unit 'sec'"),
            ("1H", "unknown unit 'H'"),
            ("nan", "finite number"),
            ("inf", "finite number"),
            ("+Infinity", "finite number"),
            ("NaN", "finite number"),
            ("h", "the unit 'h' has no number before it"),
            ("1h30", "the number '30' has no unit"),
            ("1 30", "the number '1' has no unit"),
            ("30m1h", "the unit 'h' is out of order or repeated"),
            ("1s1s", "the unit 's' is out of order or repeated"),
            ("1ms1s", "the unit 's' is out of order or repeated"),
            ("1.2.3s", "'1.2.3' is not a number"),
            (".", "'.' is not a number"),
            ("1e3", "unknown unit 'e'"),
            ("+5s", "unexpected character '+'"),
            ("1h,30m", "unexpected character ','"),
            ("18446744073709551616", "too long"),
            ("18446744073709551616s", "too long"),
            ("5124095576030432h", "too long"),
            ("99999999999999999999999999999999999999999h", "too long"),
            ("5124095576030431h1h", "out of order"),
            ("5124095576030431h59m", "too long"),
        ] {
            let e = duration_error(s);
            assert!(e.starts_with(&format!("'{s}': ")), "{s}: {e}");
            assert!(e.contains(why), "{s}: {e}");
            assert!(e.ends_with(DURATION_FORMS), "{s}: {e}");
        }
        assert_eq!(
            duration_error("5d"),
            "'5d': unknown unit 'd'; a duration is seconds (90) or numbers with the units h, m, s, ms \
             in that order (90s, 250ms, 30m, 2h, 1h30m, 1h30m15s, 1.5h)"
        );
    }
}
