//! The start date in OMPL's spelling.

/// `YYYY-MM-DD HH:MM:SS` for a Unix time in seconds, in UTC.
///
/// OMPL writes its start time with `std::put_time(localtime, "%F %T")`, i.e. local time
/// without a zone; UTC keeps results independent of the machine's zone.
pub fn ompl_date(unix_seconds: i64) -> String {
    let days = unix_seconds.div_euclid(86_400);
    let second_of_day = unix_seconds.rem_euclid(86_400);
    let (year, month, day) = civil_from_days(days);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}",
        second_of_day / 3600,
        second_of_day / 60 % 60,
        second_of_day % 60
    )
}

/// Proleptic Gregorian (year, month, day) of a day count since 1970-01-01
/// (H. Hinnant's `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z - era * 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_from_march + 2) / 5 + 1;
    let month = if month_from_march < 10 {
        month_from_march + 3
    } else {
        month_from_march - 9
    };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_dates() {
        assert_eq!(ompl_date(0), "1970-01-01 00:00:00");
        assert_eq!(ompl_date(951_782_400), "2000-02-29 00:00:00");
        assert_eq!(ompl_date(1_700_000_000), "2023-11-14 22:13:20");
        assert_eq!(ompl_date(4_107_542_399), "2100-02-28 23:59:59");
        assert_eq!(ompl_date(-1), "1969-12-31 23:59:59");
    }
}
