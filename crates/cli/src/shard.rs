//! `--shard I/N` and `--shard auto` (from the batch system's environment).

use quell_search::Shard;

/// Parses `I/N` (0 ≤ I < N) or `auto`: Slurm's `SLURM_ARRAY_TASK_ID` −
/// `SLURM_ARRAY_TASK_MIN` (0 if unset) of `SLURM_ARRAY_TASK_COUNT`, else a
/// Kubernetes Indexed Job's `JOB_COMPLETION_INDEX` of `QUELL_SHARD_COUNT`.
pub fn parse(text: &str, env: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let number = |name: &str, value: &str| -> Result<usize, String> {
        value
            .trim()
            .parse::<usize>()
            .map_err(|_| format!("--shard: {name} is not a whole number ≥ 0: {value:?}"))
    };
    let (index, count) = if text == "auto" {
        if let (Some(id), Some(count)) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT"))
        {
            let min = match env("SLURM_ARRAY_TASK_MIN") {
                Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
                None => 0,
            };
            let id = number("SLURM_ARRAY_TASK_ID", &id)?;
            let index = id.checked_sub(min).ok_or_else(|| {
                format!(
                    "--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"
                )
            })?;
            (index, number("SLURM_ARRAY_TASK_COUNT", &count)?)
        } else if let (Some(id), Some(count)) =
            (env("JOB_COMPLETION_INDEX"), env("QUELL_SHARD_COUNT"))
        {
            (
                number("JOB_COMPLETION_INDEX", &id)?,
                number("QUELL_SHARD_COUNT", &count)?,
            )
        } else {
            return Err(
                "--shard auto: needs SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT \
                 (a Slurm array job), or JOB_COMPLETION_INDEX and QUELL_SHARD_COUNT \
                 (a Kubernetes Indexed Job)"
                    .to_string(),
            );
        }
    } else {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("--shard: expected I/N or auto, got {text:?}"))?;
        (number("I", i)?, number("N", n)?)
    };
    Shard::new(index, count)
        .map_err(|_| format!("--shard: shard {index} of {count} does not exist (needs 0 ≤ I < N)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn explicit_and_auto_shards() {
        let s = parse("2/3", env(&[])).unwrap();
        assert_eq!((s.index(), s.count()), (2, 3));
        assert!(parse("3/3", env(&[])).is_err());
        assert!(parse("0/0", env(&[])).is_err());
        assert!(parse("1-3", env(&[])).is_err());
        assert!(parse("-1/3", env(&[])).is_err());
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
        ];
        let s = parse("auto", env(&slurm)).unwrap();
        assert_eq!((s.index(), s.count()), (3, 4));
        let k8s = [("JOB_COMPLETION_INDEX", "0"), ("QUELL_SHARD_COUNT", "2")];
        let s = parse("auto", env(&k8s)).unwrap();
        assert_eq!((s.index(), s.count()), (0, 2));
        let e = parse("auto", env(&[("SLURM_ARRAY_TASK_ID", "1")])).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT"), "{e}");
    }
}
