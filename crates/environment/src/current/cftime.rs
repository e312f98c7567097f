//! CF time coordinates (CF conventions §4.4.1): `<unit> since <reference>` in one of the CF
//! calendars, and the user's timestamps read in that calendar.
//!
//! Only what a current source needs: the number of seconds between a file's reference date and
//! a timestamp, in the file's calendar. Supported calendars: `standard`/`gregorian` (dates from
//! 1582-10-15, where it agrees with the proleptic Gregorian), `proleptic_gregorian`,
//! `noleap`/`365_day`, `all_leap`/`366_day`, `360_day` and `julian`. Units: seconds, minutes,
//! hours and days (CF discourages months and years, whose length is not fixed: refused).

/// A CF calendar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Calendar {
    /// `standard`/`gregorian`: the mixed Julian/Gregorian calendar, Gregorian from 1582-10-15.
    Standard,
    /// `proleptic_gregorian`.
    ProlepticGregorian,
    /// `noleap`/`365_day`.
    NoLeap,
    /// `all_leap`/`366_day`.
    AllLeap,
    /// `360_day`: twelve months of 30 days.
    Day360,
    /// `julian`.
    Julian,
}

impl Calendar {
    /// The calendar named by a `calendar` attribute (case-insensitive; absent = `standard`).
    pub fn parse(name: Option<&str>) -> Result<Calendar, String> {
        let n = name.unwrap_or("standard").trim().to_ascii_lowercase();
        Ok(match n.as_str() {
            "" | "standard" | "gregorian" => Calendar::Standard,
            "proleptic_gregorian" => Calendar::ProlepticGregorian,
            "noleap" | "365_day" => Calendar::NoLeap,
            "all_leap" | "366_day" => Calendar::AllLeap,
            "360_day" => Calendar::Day360,
            "julian" => Calendar::Julian,
            other => {
                return Err(format!(
                    "calendar `{other}` is not supported (standard, gregorian, \
                     proleptic_gregorian, noleap, 365_day, all_leap, 366_day, 360_day, julian)"
                ));
            }
        })
    }

    fn is_leap(self, year: i64) -> bool {
        match self {
            Calendar::Standard | Calendar::ProlepticGregorian => {
                year.rem_euclid(4) == 0 && (year.rem_euclid(100) != 0 || year.rem_euclid(400) == 0)
            }
            Calendar::Julian => year.rem_euclid(4) == 0,
            Calendar::NoLeap | Calendar::Day360 => false,
            Calendar::AllLeap => true,
        }
    }

    fn month_days(self, year: i64, month: u32) -> u32 {
        if self == Calendar::Day360 {
            return 30;
        }
        match month {
            1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
            4 | 6 | 9 | 11 => 30,
            _ if self.is_leap(year) => 29,
            _ => 28,
        }
    }

    /// A day count in this calendar: consecutive dates differ by one.
    fn day_number(self, year: i64, month: u32, day: u32) -> Result<i64, String> {
        if !(1..=12).contains(&month) || day == 0 || day > self.month_days(year, month) {
            return Err(format!(
                "{year:04}-{month:02}-{day:02} is not a date of the {self:?} calendar"
            ));
        }
        if self == Calendar::Standard && (year, month, day) < (1582, 10, 15) {
            return Err(format!(
                "{year:04}-{month:02}-{day:02} is before 1582-10-15, where the standard \
                 calendar switches from Julian to Gregorian: not supported"
            ));
        }
        let (y, m, d) = (year, i64::from(month), i64::from(day));
        Ok(match self {
            Calendar::Standard | Calendar::ProlepticGregorian | Calendar::Julian => {
                // Days from a fixed epoch, counting years from March (the leap day last).
                let y = if m <= 2 { y - 1 } else { y };
                let mp = (m + 9) % 12; // March = 0
                let doy = (153 * mp + 2) / 5 + d - 1;
                if self == Calendar::Julian {
                    365 * y + y.div_euclid(4) + doy
                } else {
                    365 * y + y.div_euclid(4) - y.div_euclid(100) + y.div_euclid(400) + doy
                }
            }
            Calendar::NoLeap | Calendar::AllLeap => {
                let len = if self == Calendar::NoLeap { 365 } else { 366 };
                let before: i64 = (1..month).map(|k| i64::from(self.month_days(y, k))).sum();
                len * y + before + d - 1
            }
            Calendar::Day360 => 360 * y + 30 * (m - 1) + d - 1,
        })
    }
}

/// A date and time of day with an optional offset from UTC, as written in a CF `units`
/// attribute or a configuration (`2026-03-01T06:00:00Z`, `1950-01-01 00:00:00`,
/// `2000-1-1`, `1992-10-8 15:15:42.5 -6:00`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timestamp {
    /// Year (may be negative or have fewer than four digits).
    pub year: i64,
    /// Month, 1–12.
    pub month: u32,
    /// Day of the month.
    pub day: u32,
    /// Seconds since midnight.
    pub seconds: f64,
    /// Offset from UTC, seconds (east positive): local time = UTC + offset.
    pub offset_s: f64,
}

impl Timestamp {
    /// Parses `YYYY-MM-DD[(T| )hh:mm[:ss[.f]]][Z|UTC|±hh[:mm]]`.
    pub fn parse(text: &str) -> Result<Timestamp, String> {
        let bad =
            |why: &str| format!("`{text}` is not a timestamp ({why}; e.g. 2026-03-01T06:00:00Z)");
        let s = text.trim();
        let (date, rest) = match s.find(['T', 't', ' ']) {
            Some(i) => (&s[..i], s[i + 1..].trim()),
            None => (s, ""),
        };
        let neg_year = date.starts_with('-');
        let mut parts = date.trim_start_matches('-').split('-');
        let num = |p: Option<&str>, what: &str| -> Result<i64, String> {
            p.filter(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
                .ok_or_else(|| bad(what))?
                .parse::<i64>()
                .map_err(|_| bad(what))
        };
        let year = num(parts.next(), "year")?;
        let month = num(parts.next(), "month")?;
        let day = num(parts.next(), "day")?;
        if parts.next().is_some() || !(1..=12).contains(&month) || !(1..=31).contains(&day) {
            return Err(bad("date"));
        }
        let year = if neg_year { -year } else { year };
        // Time of day, then the zone.
        let (clock, zone) = match rest
            .find(['Z', 'z', '+', '-', ' '])
            .or_else(|| rest.find("UTC"))
        {
            Some(i) => (&rest[..i], rest[i..].trim()),
            None => (rest, ""),
        };
        let mut seconds = 0.0;
        if !clock.is_empty() {
            let f: Vec<&str> = clock.split(':').collect();
            if f.len() < 2 || f.len() > 3 {
                return Err(bad("time of day"));
            }
            let h: f64 = f[0].parse().map_err(|_| bad("hour"))?;
            let m: f64 = f[1].parse().map_err(|_| bad("minute"))?;
            let sec: f64 = match f.get(2) {
                Some(x) => x.parse().map_err(|_| bad("second"))?,
                None => 0.0,
            };
            if !(0.0..24.0).contains(&h) || !(0.0..60.0).contains(&m) || !(0.0..61.0).contains(&sec)
            {
                return Err(bad("time of day"));
            }
            seconds = h * 3600.0 + m * 60.0 + sec;
        }
        let offset_s = match zone {
            "" | "Z" | "z" | "UTC" | "utc" | "GMT" => 0.0,
            z if z.starts_with('+') || z.starts_with('-') => {
                let sign = if z.starts_with('-') { -1.0 } else { 1.0 };
                let body = &z[1..];
                let (h, m) = match body.split_once(':') {
                    Some((h, m)) => (h, m),
                    None if body.len() == 4 => (&body[..2], &body[2..]),
                    None => (body, "0"),
                };
                let h: f64 = h.parse().map_err(|_| bad("zone"))?;
                let m: f64 = m.parse().map_err(|_| bad("zone"))?;
                if !(0.0..=14.0).contains(&h) || !(0.0..60.0).contains(&m) {
                    return Err(bad("zone"));
                }
                sign * (h * 3600.0 + m * 60.0)
            }
            _ => return Err(bad("zone")),
        };
        Ok(Timestamp {
            year,
            month: month as u32,
            day: day as u32,
            seconds,
            offset_s,
        })
    }

    /// Seconds from the calendar's epoch, UTC.
    fn seconds_in(&self, calendar: Calendar) -> Result<f64, String> {
        let days = calendar.day_number(self.year, self.month, self.day)?;
        Ok(days as f64 * 86_400.0 + self.seconds - self.offset_s)
    }
}

/// A time coordinate's `units` and `calendar`: `value × unit_s` seconds after `reference`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeUnits {
    /// Seconds per unit.
    pub unit_s: f64,
    /// The reference date.
    pub reference: Timestamp,
    /// The calendar.
    pub calendar: Calendar,
}

impl TimeUnits {
    /// Parses `units` (`hours since 1950-01-01 00:00:00`) in `calendar`.
    pub fn parse(units: &str, calendar: Option<&str>) -> Result<TimeUnits, String> {
        let calendar = Calendar::parse(calendar)?;
        let lower = units.to_ascii_lowercase();
        let Some(i) = lower.find(" since ") else {
            return Err(format!(
                "time units `{units}` are not `<unit> since <date>`"
            ));
        };
        let unit_s = match lower[..i].trim() {
            "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
            "minutes" | "minute" | "mins" | "min" => 60.0,
            "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
            "days" | "day" | "d" => 86_400.0,
            other => {
                return Err(format!(
                    "time unit `{other}` in `{units}` is not supported (seconds, minutes, hours, days)"
                ));
            }
        };
        let reference = Timestamp::parse(&units[i + " since ".len()..])?;
        // The reference must be a date of the calendar.
        reference.seconds_in(calendar)?;
        Ok(TimeUnits {
            unit_s,
            reference,
            calendar,
        })
    }

    /// The coordinate value of `t` in these units.
    pub fn value_of(&self, t: &Timestamp) -> Result<f64, String> {
        let dt = t.seconds_in(self.calendar)? - self.reference.seconds_in(self.calendar)?;
        Ok(dt / self.unit_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ts(s: &str) -> Timestamp {
        Timestamp::parse(s).unwrap()
    }

    #[test]
    fn gregorian_differences_match_known_day_counts() {
        let u = TimeUnits::parse("days since 1970-01-01", None).unwrap();
        // 2000-03-01 is day 11 017 of the Unix epoch; 2026-12-17 is day 20 804.
        assert_eq!(u.value_of(&ts("2000-03-01")).unwrap(), 11_017.0);
        assert_eq!(u.value_of(&ts("2026-12-17")).unwrap(), 20_804.0);
        // 1900 is not a leap year in the Gregorian calendar, 2000 is.
        assert!(Timestamp::parse("1900-02-29").is_ok());
        assert!(u.value_of(&ts("1900-02-29")).is_err());
        assert!(u.value_of(&ts("2000-02-29")).is_ok());
    }

    #[test]
    fn units_and_zones() {
        let u = TimeUnits::parse("hours since 1950-01-01 00:00:00", Some("gregorian")).unwrap();
        assert_eq!(u.unit_s, 3600.0);
        // 1950-01-01 to 2000-01-01: 18 262 days.
        assert_eq!(
            u.value_of(&ts("2000-01-01T00:00:00Z")).unwrap(),
            18_262.0 * 24.0
        );
        // 06:00 at +10:00 (AEST) is 20:00 UTC the day before.
        let a = u.value_of(&ts("2026-03-01T06:00:00+10:00")).unwrap();
        let b = u.value_of(&ts("2026-02-28T20:00:00Z")).unwrap();
        assert!((a - b).abs() < 1e-9, "{a} {b}");
        let s = TimeUnits::parse("seconds since 2026-03-01 00:00:00.0", None).unwrap();
        assert_eq!(s.value_of(&ts("2026-03-01 01:30")).unwrap(), 5400.0);
        let m = TimeUnits::parse("minutes since 1992-10-8 15:15:42.5 -6:00", None).unwrap();
        assert!((m.value_of(&ts("1992-10-08T21:16:42.5Z")).unwrap() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn other_calendars() {
        let noleap = TimeUnits::parse("days since 2000-01-01", Some("noleap")).unwrap();
        assert_eq!(noleap.value_of(&ts("2001-01-01")).unwrap(), 365.0);
        assert!(noleap.value_of(&ts("2000-02-29")).is_err());
        let leap = TimeUnits::parse("days since 2001-01-01", Some("366_day")).unwrap();
        assert_eq!(leap.value_of(&ts("2002-01-01")).unwrap(), 366.0);
        let d360 = TimeUnits::parse("days since 2000-01-01", Some("360_day")).unwrap();
        assert_eq!(d360.value_of(&ts("2000-02-30")).unwrap(), 59.0);
        assert_eq!(d360.value_of(&ts("2001-01-01")).unwrap(), 360.0);
        let jul = TimeUnits::parse("days since 1900-01-01", Some("julian")).unwrap();
        // 1900 is a Julian leap year.
        assert_eq!(jul.value_of(&ts("1901-01-01")).unwrap(), 366.0);
        let pro = TimeUnits::parse("days since 1500-01-01", Some("proleptic_gregorian")).unwrap();
        assert_eq!(pro.value_of(&ts("1501-01-01")).unwrap(), 365.0);
        assert!(TimeUnits::parse("days since 1500-01-01", Some("standard")).is_err());
    }

    #[test]
    fn refusals_name_what_is_wrong() {
        let e = TimeUnits::parse("months since 2000-01-01", None).unwrap_err();
        assert!(e.contains("months"), "{e}");
        let e = TimeUnits::parse("hours after 2000-01-01", None).unwrap_err();
        assert!(e.contains("since"), "{e}");
        let e = Calendar::parse(Some("none")).unwrap_err();
        assert!(e.contains("none"), "{e}");
        for bad in [
            "2026-13-01",
            "2026-03",
            "yesterday",
            "2026-03-01T25:00",
            "2026-03-01T06:00 +99",
        ] {
            assert!(Timestamp::parse(bad).is_err(), "{bad}");
        }
    }
}
