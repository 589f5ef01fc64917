//! The schema, versioned: each migration runs once, in order, inside a transaction, and is
//! recorded in `schema_migrations`. Applied at every start-up.

use sqlx::{PgPool, SqlitePool};

use super::StoreError;

/// (version, SQL). The same SQL serves both backends: TEXT and BIGINT columns only.
const MIGRATIONS: &[(i64, &str)] = &[
    (
        1,
        "CREATE TABLE configs (
            id TEXT PRIMARY KEY,
            name TEXT NOT NULL,
            note TEXT,
            preset TEXT NOT NULL,
            params TEXT NOT NULL,
            view TEXT,
            created_at TEXT NOT NULL
        )",
    ),
    // One row the readiness check writes: a store that cannot take a write (disk full) is not ready.
    (
        2,
        "CREATE TABLE readiness (id BIGINT PRIMARY KEY, checked_at TEXT NOT NULL)",
    ),
    // Live sessions (src/live): the last state published, its number, when last used, how it ended.
    (
        3,
        "CREATE TABLE live_sessions (
            code TEXT PRIMARY KEY,
            token_hash TEXT NOT NULL,
            state TEXT NOT NULL,
            seq BIGINT NOT NULL,
            created_ms BIGINT NOT NULL,
            updated_ms BIGINT NOT NULL,
            ended TEXT,
            ended_ms BIGINT
        )",
    ),
    // Each server instance's count of a session's followers, for the presenter's total.
    (
        4,
        "CREATE TABLE live_presence (
            code TEXT NOT NULL,
            instance TEXT NOT NULL,
            followers BIGINT NOT NULL,
            seen_ms BIGINT NOT NULL,
            PRIMARY KEY (code, instance)
        )",
    ),
    // Lessons (issue 25): immutable like configurations; the body is the lesson as the core checked it.
    (
        5,
        "CREATE TABLE lessons (
            id TEXT PRIMARY KEY,
            title TEXT NOT NULL,
            body TEXT NOT NULL,
            created_at TEXT NOT NULL
        )",
    ),
    // The question a session's followers see now (JSON), announced with its state.
    (6, "ALTER TABLE live_sessions ADD COLUMN question TEXT"),
    // A session's followers as answerers: an identity each phone keeps, not an account.
    (
        7,
        "CREATE TABLE live_answerers (
            code TEXT NOT NULL,
            follower_id TEXT NOT NULL,
            created_ms BIGINT NOT NULL,
            PRIMARY KEY (code, follower_id)
        )",
    ),
    // The questions asked in a session: the question as resolved (its answer computed), whether
    // it takes answers, whether its answer is shown.
    (
        8,
        "CREATE TABLE live_questions (
            code TEXT NOT NULL,
            qid TEXT NOT NULL,
            body TEXT NOT NULL,
            step BIGINT,
            open BIGINT NOT NULL,
            revealed BIGINT NOT NULL,
            created_ms BIGINT NOT NULL,
            PRIMARY KEY (code, qid)
        )",
    ),
    // One answer per follower and question: a second replaces the first.
    (
        9,
        "CREATE TABLE live_answers (
            code TEXT NOT NULL,
            qid TEXT NOT NULL,
            follower_id TEXT NOT NULL,
            answer TEXT NOT NULL,
            updated_ms BIGINT NOT NULL,
            PRIMARY KEY (code, qid, follower_id)
        )",
    ),
];

const LEDGER: &str = "CREATE TABLE IF NOT EXISTS schema_migrations (version BIGINT PRIMARY KEY, applied_at TEXT NOT NULL)";

macro_rules! run {
    ($pool:expr, $lock:expr) => {{
        let mut tx = $pool.begin().await?;
        if let Some(lock) = $lock {
            sqlx::query(lock).execute(&mut *tx).await?;
        }
        sqlx::query(LEDGER).execute(&mut *tx).await?;
        tx.commit().await?;
        for (version, sql) in MIGRATIONS {
            let mut tx = $pool.begin().await?;
            if let Some(lock) = $lock {
                sqlx::query(lock).execute(&mut *tx).await?;
            }
            let done: Option<(i64,)> =
                sqlx::query_as("SELECT version FROM schema_migrations WHERE version = $1")
                    .bind(version)
                    .fetch_optional(&mut *tx)
                    .await?;
            if done.is_none() {
                sqlx::query(*sql).execute(&mut *tx).await?;
                sqlx::query("INSERT INTO schema_migrations (version, applied_at) VALUES ($1, $2)")
                    .bind(version)
                    .bind(super::id::now_rfc3339())
                    .execute(&mut *tx)
                    .await?;
            }
            tx.commit().await?;
        }
        Ok(())
    }};
}

pub async fn run_sqlite(pool: &SqlitePool) -> Result<(), StoreError> {
    run!(pool, None::<&'static str>)
}

/// Several instances may start at once against one database: an advisory lock held for each
/// migration's transaction lets exactly one of them apply it.
pub async fn run_postgres(pool: &PgPool) -> Result<(), StoreError> {
    run!(pool, Some("SELECT pg_advisory_xact_lock(7261004)"))
}
