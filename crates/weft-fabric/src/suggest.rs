//! "Did you mean" suggestions for misspelt keys and preset names.

/// The candidate nearest to `word` by edit distance, if it is close enough to be a
/// plausible typo: at most 2 edits, and fewer than half of the word's characters.
pub fn nearest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let limit = 2
        .min(word.chars().count().div_ceil(2).saturating_sub(1))
        .max(1);
    candidates
        .iter()
        .map(|&c| (levenshtein(word, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Edit distance (insertions, deletions, substitutions) between two strings, by characters.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_by_hand() {
        assert_eq!(levenshtein("gama_s", "gamma_s"), 1);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("eta", "eta"), 0);
    }

    #[test]
    fn suggests_only_close_names() {
        let keys = ["eta", "kd", "gamma_s", "gamma_v", "coverage"];
        assert_eq!(nearest("gama_s", &keys), Some("gamma_s"));
        assert_eq!(nearest("coverag", &keys), Some("coverage"));
        assert_eq!(nearest("colour", &keys), None);
        // A two-letter word one edit from "kd" is a plausible typo; "xy" is not close to anything.
        assert_eq!(nearest("kv", &keys), Some("kd"));
        assert_eq!(nearest("xy", &keys), None);
    }
}
