//! Shards of a `sweep` or `map`: `--shard I/N` computes rows I, I + N, … of the table
//! after a first line that names the share, and `merge` puts the shards' rows back in the
//! whole table's order, so that a cluster's job array (docs/python.md) gives exactly the
//! unsharded table.

use super::CliError;
use hydroservo_core::session::table::Table;

/// One share of a table's rows: rows `index`, `index` + `count`, … (0-based `index`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Shard {
    /// Which share, 0-based (the flag's I − 1).
    pub index: usize,
    /// How many shares (N).
    pub count: usize,
}

/// A `--shard` that is not `I/N` with 1 ≤ I ≤ N ≤ 100000.
#[derive(Debug, thiserror::Error)]
#[error("{0}: expected I/N with 1 ≤ I ≤ N ≤ 100000, such as 2/8")]
pub(super) struct ShardError(String);

/// Reads `I/N` (1 ≤ I ≤ N ≤ 100000).
pub(super) fn parse(text: &str) -> Result<Shard, ShardError> {
    let bad = || ShardError(text.to_owned());
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n || n > 100_000 {
        return Err(bad());
    }
    Ok(Shard {
        index: i - 1,
        count: n,
    })
}

/// The first line of a shard's table: `# hydroservo shard I/N of M rows`.
pub(super) fn line(shard: Shard, total: usize) -> String {
    format!(
        "# hydroservo shard {}/{} of {total} rows\n",
        shard.index + 1,
        shard.count
    )
}

/// `merge`: the shards' tables read and checked (one table, every shard once, each with
/// its rows), their rows put back in the whole table's order.
pub(super) fn merge(files: &[std::path::PathBuf]) -> Result<Table, CliError> {
    let mut shards: Vec<(Shard, usize, Table, String)> = Vec::new();
    for path in files {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::Input(format!("cannot read {name}: {e}")))?;
        let (first, body) = text.split_once('\n').unwrap_or((&text, ""));
        let (shard, total) = read_shard_line(first).ok_or_else(|| {
            CliError::Input(format!(
                "{name}: not a shard (its first line is not `# hydroservo shard I/N of M \
                 rows`; write shards with --shard I/N)"
            ))
        })?;
        let table = Table::from_csv(body).map_err(|e| CliError::Input(format!("{name}: {e}")))?;
        shards.push((shard, total, table, name));
    }
    let (count, total) = (shards[0].0.count, shards[0].1);
    for (s, t, table, name) in &shards {
        if s.count != count || *t != total || table.headers != shards[0].2.headers {
            return Err(CliError::Input(format!(
                "{name} is a shard of another table than {} (shard {}/{} of {t} rows)",
                shards[0].3,
                s.index + 1,
                s.count
            )));
        }
        let expected = (total + count - 1 - s.index) / count;
        if table.rows.len() != expected {
            return Err(CliError::Input(format!(
                "{name}: shard {}/{count} has {} rows, expected {expected}",
                s.index + 1,
                table.rows.len()
            )));
        }
    }
    let mut by_index: Vec<Option<&Table>> = vec![None; count];
    for (s, _, table, name) in &shards {
        if by_index[s.index].replace(table).is_some() {
            return Err(CliError::Input(format!(
                "{name}: shard {}/{count} is given twice",
                s.index + 1
            )));
        }
    }
    let missing: Vec<String> = (by_index.iter().enumerate())
        .filter(|(_, t)| t.is_none())
        .map(|(i, _)| (i + 1).to_string())
        .collect();
    if !missing.is_empty() {
        return Err(CliError::Input(format!(
            "shards {} of {count} are missing",
            missing.join(", ")
        )));
    }
    let tables: Vec<&Table> = by_index.into_iter().flatten().collect();
    Ok(Table {
        headers: shards[0].2.headers.clone(),
        rows: (0..total)
            .map(|g| tables[g % count].rows[g / count].clone())
            .collect(),
    })
}

/// Most rows a shard line may announce (a sweep or a map has at most 10,000).
const MAX_ROWS: usize = 1_000_000;

/// `# hydroservo shard I/N of M rows`: the shard (0-based) and M, within the bounds of
/// `--shard` (N ≤ 100000) and M ≤ [`MAX_ROWS`].
fn read_shard_line(line: &str) -> Option<(Shard, usize)> {
    let rest = line.trim_end().strip_prefix("# hydroservo shard ")?;
    let (share, rest) = rest.split_once(" of ")?;
    let total: usize = rest.strip_suffix(" rows")?.parse().ok()?;
    (total <= MAX_ROWS).then_some(())?;
    Some((parse(share).ok()?, total))
}
