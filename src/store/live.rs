//! Live sessions in the store: one row a session (its token's hash, the last state published and
//! its number, when it was last used, whether and why it ended), and one row per session and
//! server instance counting that instance's followers. With PostgreSQL every change is also
//! announced on the `stirling_live` channel, so that the other instances pass it on.

use sqlx::Row;

use super::{Backend, Store, StoreError};

/// The PostgreSQL channel a change of a session is announced on; the payload is its code.
pub const CHANNEL: &str = "stirling_live";

/// A session as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveRow {
    pub code: String,
    /// SHA-256 of the presenter token, lower-case hex.
    pub token_hash: String,
    /// The last state published (JSON, as checked by the core).
    pub state: String,
    /// How many states have been published; 0 for the initial one.
    pub seq: i64,
    /// Milliseconds since the Unix epoch of the last publish (or the start).
    pub updated_ms: i64,
    /// Why it ended ("ended by the presenter", "idle"), if it has.
    pub ended: Option<String>,
    /// The question its followers see now (JSON: `crate::live::Asked`), if one was asked.
    pub question: Option<String>,
}

/// Milliseconds since the Unix epoch, now.
pub fn now_ms() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis() as i64)
        .unwrap_or(0)
}

fn row<R: Row>(r: &R) -> Result<LiveRow, StoreError>
where
    for<'a> &'a str: sqlx::ColumnIndex<R>,
    for<'a> String: sqlx::Decode<'a, R::Database> + sqlx::Type<R::Database>,
    for<'a> Option<String>: sqlx::Decode<'a, R::Database> + sqlx::Type<R::Database>,
    for<'a> i64: sqlx::Decode<'a, R::Database> + sqlx::Type<R::Database>,
{
    Ok(LiveRow {
        code: r.try_get("code")?,
        token_hash: r.try_get("token_hash")?,
        state: r.try_get("state")?,
        seq: r.try_get("seq")?,
        updated_ms: r.try_get("updated_ms")?,
        ended: r.try_get("ended")?,
        question: r.try_get("question")?,
    })
}

impl Store {
    /// Starts a session; `false` if the code is taken (the caller draws another).
    pub async fn live_create(
        &self,
        code: &str,
        token_hash: &str,
        state: &str,
    ) -> Result<bool, StoreError> {
        let now = now_ms();
        let n = on_pool!(self, |pool| sqlx::query(
            "INSERT INTO live_sessions (code, token_hash, state, seq, created_ms, updated_ms) \
             VALUES ($1, $2, $3, 0, $4, $4) ON CONFLICT (code) DO NOTHING",
        )
        .bind(code)
        .bind(token_hash)
        .bind(state)
        .bind(now)
        .execute(pool)
        .await?
        .rows_affected());
        Ok(n == 1)
    }

    /// The session with this code, ended or not.
    pub async fn live_get(&self, code: &str) -> Result<Option<LiveRow>, StoreError> {
        on_pool!(self, |pool| {
            sqlx::query(
            "SELECT code, token_hash, state, seq, updated_ms, ended, question FROM live_sessions WHERE code = $1"
        )
            .bind(code)
            .fetch_optional(pool)
            .await?
            .map(|r| row(&r))
            .transpose()
        })
    }

    /// Publishes `state` to a session that has not ended: its new number, or `None`.
    pub async fn live_publish(&self, code: &str, state: &str) -> Result<Option<i64>, StoreError> {
        let now = now_ms();
        let seq: Option<i64> = match &self.backend {
            // One round trip: the update, and its announcement to the other instances.
            Backend::Postgres(pool) => sqlx::query_scalar(
                "WITH u AS (UPDATE live_sessions SET state = $2, seq = seq + 1, updated_ms = $3 \
                 WHERE code = $1 AND ended IS NULL RETURNING seq) \
                 SELECT seq FROM u, LATERAL (SELECT pg_notify($4, $1)) n",
            )
            .bind(code)
            .bind(state)
            .bind(now)
            .bind(CHANNEL)
            .fetch_optional(pool)
            .await?,
            Backend::Sqlite(pool) => {
                sqlx::query_scalar(
                    "UPDATE live_sessions SET state = $2, seq = seq + 1, updated_ms = $3 \
                 WHERE code = $1 AND ended IS NULL RETURNING seq",
                )
                .bind(code)
                .bind(state)
                .bind(now)
                .fetch_optional(pool)
                .await?
            }
        };
        Ok(seq)
    }

    /// Ends a session that has not ended; whether it did.
    pub async fn live_end(&self, code: &str, reason: &str) -> Result<bool, StoreError> {
        let n = on_pool!(self, |pool| {
            sqlx::query(
            "UPDATE live_sessions SET ended = $2, ended_ms = $3 WHERE code = $1 AND ended IS NULL",
        )
        .bind(code)
        .bind(reason)
        .bind(now_ms())
        .execute(pool)
        .await?
        .rows_affected()
        });
        if n == 1 {
            self.live_announce(code).await?;
        }
        Ok(n == 1)
    }

    /// Ends every session not published to since `before_ms`; their codes. Sessions that ended
    /// more than `forget_before_ms` ago are deleted (a link to one then finds nothing).
    pub async fn live_end_idle(
        &self,
        before_ms: i64,
        forget_before_ms: i64,
    ) -> Result<Vec<String>, StoreError> {
        let now = now_ms();
        let codes: Vec<String> = on_pool!(self, |pool| {
            sqlx::query("DELETE FROM live_sessions WHERE ended IS NOT NULL AND ended_ms < $1")
                .bind(forget_before_ms)
                .execute(pool)
                .await?;
            for sql in [
                "DELETE FROM live_answerers WHERE code NOT IN (SELECT code FROM live_sessions)",
                "DELETE FROM live_questions WHERE code NOT IN (SELECT code FROM live_sessions)",
                "DELETE FROM live_answers WHERE code NOT IN (SELECT code FROM live_sessions)",
            ] {
                sqlx::query(sql).execute(pool).await?;
            }
            sqlx::query("DELETE FROM live_presence WHERE seen_ms < $1")
                .bind(before_ms)
                .execute(pool)
                .await?;
            sqlx::query_scalar(
                "UPDATE live_sessions SET ended = 'idle', ended_ms = $2 \
                 WHERE ended IS NULL AND updated_ms < $1 RETURNING code",
            )
            .bind(before_ms)
            .bind(now)
            .fetch_all(pool)
            .await?
        });
        for code in &codes {
            self.live_announce(code).await?;
        }
        Ok(codes)
    }

    /// How many sessions are running (not ended).
    pub async fn live_running(&self) -> Result<i64, StoreError> {
        Ok(on_pool!(self, |pool| sqlx::query_scalar(
            "SELECT COUNT(*) FROM live_sessions WHERE ended IS NULL"
        )
        .fetch_one(pool)
        .await?))
    }

    /// Records how many followers `instance` has on each session of `counts` now.
    pub async fn live_presence(
        &self,
        instance: &str,
        counts: &[(String, i64)],
    ) -> Result<(), StoreError> {
        let now = now_ms();
        for (code, n) in counts {
            on_pool!(self, |pool| {
                sqlx::query(
                "INSERT INTO live_presence (code, instance, followers, seen_ms) VALUES ($1, $2, $3, $4) \
                 ON CONFLICT (code, instance) DO UPDATE SET followers = excluded.followers, seen_ms = excluded.seen_ms",
            )
            .bind(code)
            .bind(instance)
            .bind(n)
            .bind(now)
            .execute(pool)
            .await
            .map(drop)?
            });
        }
        Ok(())
    }

    /// Followers of `code` on instances other than `instance`, as they recorded since `since_ms`.
    pub async fn live_followers_elsewhere(
        &self,
        code: &str,
        instance: &str,
        since_ms: i64,
    ) -> Result<i64, StoreError> {
        let n: Option<i64> = on_pool!(self, |pool| sqlx::query_scalar(
            "SELECT CAST(SUM(followers) AS BIGINT) FROM live_presence \
             WHERE code = $1 AND instance <> $2 AND seen_ms >= $3"
        )
        .bind(code)
        .bind(instance)
        .bind(since_ms)
        .fetch_one(pool)
        .await?);
        Ok(n.unwrap_or(0))
    }

    /// Tells the other instances (PostgreSQL) that session `code` changed; nothing on SQLite.
    pub(super) async fn live_announce(&self, code: &str) -> Result<(), StoreError> {
        if let Backend::Postgres(pool) = &self.backend {
            sqlx::query("SELECT pg_notify($1, $2)")
                .bind(CHANNEL)
                .bind(code)
                .execute(pool)
                .await?;
        }
        Ok(())
    }

    /// The PostgreSQL pool, for the listener that relays other instances' changes.
    pub fn postgres(&self) -> Option<&sqlx::PgPool> {
        match &self.backend {
            Backend::Postgres(pool) => Some(pool),
            Backend::Sqlite(_) => None,
        }
    }
}
