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

/// A jump's headline figures, as every summary, title and table leads with them
/// ([`JumpFigures::caption`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpFigures {
    /// Whether the model took off (left the ground with its CoM moving up).
    pub took_off: bool,
    /// The CoM's apex in the first flight minus its height at takeoff, m.
    pub flight_height_m: Option<f64>,
    /// The CoM's vertical velocity at takeoff, m/s.
    pub takeoff_velocity_m_s: Option<f64>,
    /// The takeoff's time, s.
    pub takeoff_time_s: Option<f64>,
    /// The CoM's highest point above its start, m.
    pub com_rise_m: f64,
    /// H, the paper's objective: the measured point's highest point, m.
    pub height_m: f64,
}

impl JumpFigures {
    /// The figures in one line, as a biomechanist reads them first: the flight height, the
    /// takeoff velocity and time, the CoM's rise, then H; or plainly `no takeoff`.
    ///
    /// ```
    /// use jump_report::format::JumpFigures;
    /// let mut f = JumpFigures {
    ///     took_off: true,
    ///     flight_height_m: Some(0.312),
    ///     takeoff_velocity_m_s: Some(2.474),
    ///     takeoff_time_s: Some(0.405),
    ///     com_rise_m: 0.42,
    ///     height_m: 2.12,
    /// };
    /// assert_eq!(
    ///     f.caption(),
    ///     "flight 0.312 m, takeoff 2.47 m/s at 0.405 s, CoM rise 0.420 m, H 2.120 m"
    /// );
    /// f.took_off = false;
    /// assert_eq!(f.caption(), "no takeoff, CoM rise 0.420 m, H 2.120 m");
    /// ```
    pub fn caption(&self) -> String {
        let h = format!("H {} m", fixed(self.height_m, 3));
        match (
            self.flight_height_m,
            self.takeoff_velocity_m_s,
            self.takeoff_time_s,
        ) {
            (Some(flight), Some(vy), Some(t)) if self.took_off => format!(
                "flight {} m, takeoff {} m/s at {} s, CoM rise {} m, {h}",
                fixed(flight, 3),
                fixed(vy, 2),
                fixed(t, 3),
                fixed(self.com_rise_m, 3),
            ),
            _ => format!("no takeoff, CoM rise {} m, {h}", fixed(self.com_rise_m, 3)),
        }
    }
}
