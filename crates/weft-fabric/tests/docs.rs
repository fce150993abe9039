//! The examples in docs/fabric-format.md are valid fabric files, and what they say holds.

use weft_bsdf::{Rgb, preset};

#[test]
fn the_documented_example_parses_to_what_it_says() {
    let doc = include_str!("../../../docs/fabric-format.md");
    let example = doc
        .split("```toml\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("a toml example");
    let got = weft_fabric::parse(example, "docs/fabric-format.md").unwrap();
    let mut want = preset("linen-plain").unwrap();
    want.gap = Rgb::splat(0.02);
    want.threads[0].gamma_s = 8.0;
    want.threads[0].albedo = Rgb::new(0.1, 0.3, 0.4);
    want.threads[1].gamma_s = 8.0;
    assert_eq!(got, want);
}

#[test]
fn the_documented_messages_are_the_real_ones() {
    // The doc quotes messages; each quoted line must be a prefix of what the parser says
    // for a file that has that problem.
    let doc = include_str!("../../../docs/fabric-format.md");
    let cases = [
        (
            "preset = \"linen-plain\"\n\n[warp]\neta = 1.5\n\n\ngama_s = 3\n",
            "fabric.toml:7:1: unknown key 'gama_s' in [warp]; expected one of: eta, albedo, kd, gamma_s, gamma_v, coverage, offsets, lengths; did you mean 'gamma_s'?",
        ),
        (
            "preset = \"velvet\"\n[warp]\neta = \"1.46\"\n",
            "fabric.toml:3:7: 'warp.eta' must be a number, found the string \"1.46\"",
        ),
        (
            "preset = \"velvet\"\n[warp]\noffsets = [-25.0, 95.0]\n",
            "fabric.toml:3:19: invalid value for 'warp.offsets[1]': expected an angle in [-90, 90] degrees, got 95",
        ),
        (
            "\npreset = \"linen-plian\"\n",
            "fabric.toml:2:10: unknown preset 'linen-plian'; expected one of: linen-plain, ",
        ),
    ];
    let full_thread = "eta = 1.46\nalbedo = [0.1, 0.2, 0.3]\nkd = 0.3\ngamma_s = 12\ngamma_v = 24\ncoverage = 0.3\noffsets = [0]\n";
    let missing = format!(
        "[warp]\n{}\n[weft]\n{full_thread}",
        full_thread.replace("gamma_v = 24\n", "")
    );
    let eta = format!("preset = \"velvet\"\n{}[weft]\neta = 1.0\n", "\n".repeat(8));
    let cases = cases.into_iter().map(|(t, m)| (t.to_owned(), m)).chain([
        (missing, "fabric.toml:1:1: missing 'warp.gamma_v': without a preset, every thread parameter except 'lengths' must be given (or set `preset = \"KEY\"` at the top)"),
        (eta, "fabric.toml:11:1: invalid value for 'weft.eta': expected an index of refraction > 1, got 1"),
    ]);
    for (text, message) in cases {
        let e = weft_fabric::parse(&text, "fabric.toml")
            .unwrap_err()
            .to_string();
        // The doc may abbreviate a line with "..."; compare up to it.
        let quoted = doc
            .lines()
            .find(|l| l.starts_with(&message[..24]))
            .unwrap_or_else(|| panic!("the doc quotes {message}"));
        let quoted = quoted.split("...").next().unwrap();
        assert!(e.starts_with(quoted), "doc: {quoted}\nreal: {e}");
        assert!(e.starts_with(message), "{e}");
    }
}

/// The WIF draft of docs/weave.md reads without warnings to the matrix the page prints,
/// a 2/2 z twill, with its two colours.
#[test]
fn the_weave_page_draft_gives_its_matrix() {
    let doc = include_str!("../../../docs/weave.md");
    let draft = doc
        .split("```ini\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("an ini example");
    let d = weft_fabric::read_wif(draft.as_bytes(), "twill-2-2.wif", true).unwrap();
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    let want =
        weft_bsdf::weave::WeaveMatrix::twill(2, 2, weft_bsdf::weave::TwillDirection::Z).unwrap();
    assert_eq!(d.matrix, want);
    for row in want.row_strings() {
        assert!(doc.contains(&format!("\n{row}\n")), "the page prints {row}");
    }
    let [warp, weft] = d.colors.unwrap();
    assert_eq!(warp[0], Some([40.0 / 255.0, 60.0 / 255.0, 150.0 / 255.0]));
    assert_eq!(weft[3], Some([230.0 / 255.0, 220.0 / 255.0, 200.0 / 255.0]));
}
