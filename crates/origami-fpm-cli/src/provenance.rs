//! Where a results file comes from: the command that regenerates it, the date, the commit and
//! the machine, for the first line of `docs/results/*.md`.

use origami_fpm::error::count;

/// The first line of a results file: the command that regenerates it, the date, the commit
/// and the machine.
pub fn provenance(command: &str, date: &str, commit: &str, machine: &str) -> String {
    format!("Regenerate with `{command}`; written {date}, commit {commit}, on {machine}.")
}

/// Today's date (UTC), `YYYY-MM-DD`.
pub fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil_date((secs / 86_400) as i64);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date (year, month, day) of `days` since 1970-01-01, by counting
/// 400-year eras of 146 097 days from 0000-03-01 (March first puts the leap day last).
fn civil_date(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097); // day of the era, 0 ..= 146 096
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // year of the era
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // day of the year from March 1
    let mp = (5 * doy + 2) / 153; // month from March, 0 ..= 11
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// The checkout's commit (`git rev-parse --short HEAD`), or "unknown" outside a git checkout.
pub fn commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// The CPU model (`model name` in /proc/cpuinfo, where there is one) and the cores this
/// process may use.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, name)| name.split_whitespace().collect::<Vec<_>>().join(" "))
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu} ({})", count(cores as u64, "core", "cores"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates_of_known_days() {
        assert_eq!(civil_date(0), (1970, 1, 1));
        assert_eq!(civil_date(-1), (1969, 12, 31));
        assert_eq!(civil_date(11_016), (2000, 2, 29));
        assert_eq!(civil_date(11_017), (2000, 3, 1));
        assert_eq!(civil_date(19_723), (2024, 1, 1));
        assert_eq!(civil_date(20_147), (2025, 2, 28));
    }

    #[test]
    fn the_header_names_command_date_commit_and_machine() {
        assert_eq!(
            provenance(
                "origami-fpm tradeoff --loops 3 --out docs/results",
                "2025-02-28",
                "1a2b3c4",
                "AMD EPYC 7B13 (2 cores)"
            ),
            "Regenerate with `origami-fpm tradeoff --loops 3 --out docs/results`; written 2025-02-28, commit 1a2b3c4, on AMD EPYC 7B13 (2 cores)."
        );
        let date = today();
        assert_eq!(date.len(), 10, "{date}");
        assert!(machine().ends_with(" cores)") || machine().ends_with(" core)"));
    }
}
