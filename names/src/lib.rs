//! "Did you mean ...?" for misspelt names: the closest candidate by edit distance, offered only
//! when it is close enough to be a plausible typo. Shared by the model language's compile
//! errors (`kane-sym`) and the command line's messages (`kane-cli`).

/// Optimal-string-alignment distance: insertions, deletions, substitutions and transpositions of
/// adjacent characters each cost 1 (so `to_chlid` is one step from `to_child`).
pub fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // Three rows of the dynamic-programming table: i-2, i-1, i.
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur: Vec<usize> = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(before[j - 2] + 1);
            }
            cur[j] = d;
        }
        std::mem::swap(&mut before, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate closest to `name`, if it is a plausible misspelling: at most one edit for
/// names of up to 4 characters, two up to 8, three beyond, and fewer edits than either name
/// has characters (`j` is not a misspelling of `m`); a difference in case only, or one name
/// being a prefix of the other of at least 3 characters (`diagonal` for `diag`), always counts.
/// No suggestion when two candidates are equally close (`R3` for `R1` or `R2`).
pub fn closest<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    let len = name.chars().count();
    let limit = match len {
        0..=4 => 1,
        5..=8 => 2,
        _ => 3,
    };
    let mut best: Option<(usize, &str)> = None;
    let mut tied = false;
    for c in candidates {
        if c == name {
            continue;
        }
        let clen = c.chars().count();
        let prefix = len.min(clen) >= 3 && (c.starts_with(name) || name.starts_with(c));
        let d = if c.eq_ignore_ascii_case(name) {
            0
        } else {
            distance(name, c)
        };
        let close = d == 0 || prefix || (d <= limit && d < len && d < clen);
        if !close {
            continue;
        }
        match best {
            Some((bd, _)) if d > bd => {}
            Some((bd, _)) if d == bd => tied = true,
            _ => {
                best = Some((d, c));
                tied = false;
            }
        }
    }
    if tied {
        return None;
    }
    best.map(|(_, c)| c.to_string())
}

/// `` `a`, `b` or `c` ``.
pub fn either(candidates: &[&str]) -> String {
    let all: Vec<String> = candidates.iter().map(|c| format!("`{c}`")).collect();
    match all.len() {
        0 => String::new(),
        1 => all[0].clone(),
        n => format!("{} or {}", all[..n - 1].join(", "), all[n - 1]),
    }
}

/// `` `a`, `b`, `c` ``.
pub fn all(candidates: &[&str]) -> String {
    let all: Vec<String> = candidates.iter().map(|c| format!("`{c}`")).collect();
    all.join(", ")
}

/// The end of an "unknown name" message: `; did you mean `x`?` when a candidate is close,
/// otherwise `list(candidates)` when there are at least one and at most `list_at_most`
/// candidates, otherwise nothing.
pub fn hint(
    name: &str,
    candidates: &[&str],
    list_at_most: usize,
    list: impl FnOnce(&[&str]) -> String,
) -> String {
    if let Some(c) = closest(name, candidates.iter().copied()) {
        return format!("; did you mean `{c}`?");
    }
    if candidates.is_empty() || candidates.len() > list_at_most {
        return String::new();
    }
    list(candidates)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(distance("", ""), 0);
        assert_eq!(distance("mass", "mass"), 0);
        assert_eq!(distance("to_chlid", "to_child"), 1);
        assert_eq!(distance("m_p", "m_p1"), 1);
        assert_eq!(distance("kitten", "sitting"), 3);
        assert_eq!(distance("", "abc"), 3);
        assert_eq!(distance("ca", "abc"), 3);
    }

    #[test]
    fn suggestions_only_when_close() {
        let params = ["m_b", "m_p1", "m_p2", "ib1"];
        assert_eq!(closest("m_p", params), None);
        assert_eq!(closest("R3", ["R1", "R2"]), None);
        assert_eq!(closest("m_pl", params), None);
        assert_eq!(closest("mp1", params), Some("m_p1".into()));
        assert_eq!(closest("mass_of_b", params), None);
        assert_eq!(closest("IB1", params), Some("ib1".into()));
        assert_eq!(closest("x", ["y"]), None);
        assert_eq!(closest("j", ["m", "i"]), None);
        assert_eq!(closest("R3", ["B", "R1"]), Some("R1".into()));
        assert_eq!(closest("xy", ["ab"]), None);
        assert_eq!(closest("diagonal", ["diag", "full"]), Some("diag".into()));
        assert_eq!(closest("di", ["diag"]), None);
        assert_eq!(
            closest("to_chlid", ["at", "to_child"]),
            Some("to_child".into())
        );
        assert_eq!(closest("colour", ["mass", "inertia"]), None);
    }

    #[test]
    fn hints() {
        let expected = |l: &[&str]| format!("; expected {}", either(l));
        assert_eq!(
            hint("colour", &["mass", "inertia"], 6, expected),
            "; expected `mass` or `inertia`"
        );
        assert_eq!(
            hint("mas", &["mass", "inertia"], 6, expected),
            "; did you mean `mass`?"
        );
        assert_eq!(hint("zz", &["a", "b", "c"], 2, expected), "");
        assert_eq!(
            hint("zz", &["a", "b", "c"], 3, expected),
            "; expected `a`, `b` or `c`"
        );
        assert_eq!(hint("zz", &[], 3, expected), "");
    }
}
