//! A participant's session plan: the condition order from a balanced Latin square (Williams
//! design) chosen by the participant's number, the blocks, and each block's seed. Pure: the
//! same study file and participant id give the same plan (decision 0020).

use super::config::StudyConfig;

/// Why a participant id cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// The id is not a safe folder name with a number in it.
    #[error(
        "--participant {0:?}: expected letters, digits, _ and - (at most 64), ending in the participant's number (P07)"
    )]
    BadId(String),
}

/// One block of a session.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// 1-based position in the session.
    pub index: usize,
    /// Index into the study's conditions.
    pub condition: usize,
    /// The seed of the block's run (every stream of decision 0002 derives from it).
    pub seed: u64,
    /// The folder name under `blocks/`: `02_agent_follows`.
    pub folder: String,
}

/// A participant's plan.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionPlan {
    /// The participant's id, as given.
    pub participant: String,
    /// The number in the id.
    pub number: u64,
    /// The Latin square's row used (0-based).
    pub square_row: usize,
    /// The condition order (indices into the study's conditions).
    pub order: Vec<usize>,
    /// The blocks, in order.
    pub blocks: Vec<Block>,
}

/// The number a participant id ends in: `P07` → 7.
pub fn participant_number(id: &str) -> Result<u64, PlanError> {
    let bad = || PlanError::BadId(id.to_string());
    let safe =
        !id.is_empty() && id.len() <= 64 && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    let digits: String =
        id.chars().rev().take_while(char::is_ascii_digit).collect::<Vec<_>>().into_iter().rev().collect();
    if !safe || digits.is_empty() || digits.len() > 9 {
        return Err(bad());
    }
    digits.parse().map_err(|_| bad())
}

/// The rows of a balanced Latin square of `n` conditions. Row 0 is 0, 1, n−1, 2, n−2, …; row r
/// adds r to each entry (mod n). For even n each condition follows every other exactly once
/// over the n rows; for odd n the mirrored rows are added, 2n rows in all.
pub fn latin_square(n: usize) -> Vec<Vec<usize>> {
    let first: Vec<usize> = (0..n)
        .map(|j| {
            if j == 0 {
                0
            } else if j % 2 == 1 {
                j.div_ceil(2)
            } else {
                n - j / 2
            }
        })
        .collect();
    let mut rows: Vec<Vec<usize>> = (0..n).map(|r| first.iter().map(|&c| (c + r) % n).collect()).collect();
    if n % 2 == 1 && n > 1 {
        let mirrored: Vec<Vec<usize>> = rows.iter().map(|r| r.iter().rev().copied().collect()).collect();
        rows.extend(mirrored);
    }
    rows
}

/// The plan of participant `id` in `study`: row `(number − 1) mod rows` of the square; the
/// order is repeated `blocks_per_condition` times; block `b` (1-based) has seed
/// `study.seed + 1000 · number + b`.
pub fn plan(study: &StudyConfig, id: &str) -> Result<SessionPlan, PlanError> {
    let number = participant_number(id)?;
    let square = latin_square(study.conditions.len());
    let square_row = (number.saturating_sub(1) % square.len() as u64) as usize;
    let order = square[square_row].clone();
    let blocks = (0..study.blocks_per_condition as usize)
        .flat_map(|_| order.iter().copied())
        .enumerate()
        .map(|(i, condition)| Block {
            index: i + 1,
            condition,
            seed: study.seed.wrapping_add(number.wrapping_mul(1000)).wrapping_add(i as u64 + 1),
            folder: format!("{:02}_{}", i + 1, study.conditions[condition].name),
        })
        .collect();
    Ok(SessionPlan { participant: id.to_string(), number, square_row, order, blocks })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every ordered pair (a, b), a ≠ b, follows in the rows exactly `times` times.
    fn carryover_balanced(rows: &[Vec<usize>], n: usize, times: usize) -> bool {
        let mut count = vec![vec![0; n]; n];
        for row in rows {
            for pair in row.windows(2) {
                count[pair[0]][pair[1]] += 1;
            }
        }
        (0..n).all(|a| (0..n).all(|b| a == b || count[a][b] == times))
    }

    #[test]
    fn the_square_is_latin_and_balanced() {
        for n in 1..=7 {
            let rows = latin_square(n);
            for row in &rows {
                let mut sorted = row.clone();
                sorted.sort();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "n={n}: {row:?}");
            }
            for col in 0..n {
                let mut seen: Vec<usize> = rows[..n].iter().map(|r| r[col]).collect();
                seen.sort();
                assert_eq!(seen, (0..n).collect::<Vec<_>>(), "n={n}, column {col}");
            }
            let times = if n % 2 == 1 && n > 1 { 2 } else { 1 };
            assert!(carryover_balanced(&rows, n, times), "n={n}: {rows:?}");
        }
        assert_eq!(latin_square(4), vec![vec![0, 1, 3, 2], vec![1, 2, 0, 3], vec![2, 3, 1, 0], vec![3, 0, 2, 1]]);
    }

    #[test]
    fn the_id_number_picks_the_row() {
        assert_eq!(participant_number("P07"), Ok(7));
        assert_eq!(participant_number("lab2-s12"), Ok(12));
        assert!(participant_number("P").is_err());
        assert!(participant_number("../P1").is_err());
        assert!(participant_number("7a").is_err());
    }
}
