//! Numbers as the titles and the tables show them.

/// `x` with `decimals` decimals, without the sign of a negative zero: `-0.0001` prints as
/// `0.000`, not `-0.000`.
///
/// ```
/// assert_eq!(jump_report::format::fixed(-0.0001, 3), "0.000");
/// assert_eq!(jump_report::format::fixed(-0.25, 1), "-0.2");
/// ```
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Like [`fixed`] with an explicit sign (`+0.000` for a negative zero).
///
/// ```
/// assert_eq!(jump_report::format::signed(-0.0001, 3), "+0.000");
/// assert_eq!(jump_report::format::signed(1.5, 1), "+1.5");
/// ```
pub fn signed(x: f64, decimals: usize) -> String {
    let s = fixed(x, decimals);
    if s.starts_with('-') {
        s
    } else {
        format!("+{s}")
    }
}

/// `n` and `noun`, the noun in the plural unless `n` is 1 (`1 session`, `2 sessions`).
///
/// ```
/// assert_eq!(jump_report::format::count(1, "session"), "1 session");
/// assert_eq!(jump_report::format::count(3, "thread"), "3 threads");
/// ```
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
