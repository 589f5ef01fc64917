//! Saved configurations: one `Store` type over SQLite (the default, a file) or PostgreSQL (for
//! several server instances behind a load balancer). Records are immutable: a save always makes a
//! new id, and nothing updates or deletes one. The handlers never see which backend it is.

mod id;
mod migrations;

use serde::Serialize;
use serde_json::Value;
use sqlx::postgres::{PgConnectOptions, PgPool, PgPoolOptions};
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{ConnectOptions, Row};
use std::path::Path;
use std::str::FromStr;
use std::time::Duration;
use utoipa::ToSchema;

pub use id::{looks_like_id, new_id};

/// A configuration as saved: validated before it gets here.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Config {
    pub id: String,
    pub name: String,
    pub note: Option<String>,
    /// The preset the configuration started from.
    pub preset: String,
    /// All 14 parameters, SI units.
    #[schema(value_type = Object)]
    pub params: Value,
    /// How the page showed it (swept parameter, Nyquist view), if given.
    #[schema(value_type = Option<Object>)]
    pub view: Option<Value>,
    /// RFC 3339, UTC.
    pub created_at: String,
}

/// What a save writes; the store adds the id and the time.
pub struct NewConfig {
    pub name: String,
    pub note: Option<String>,
    pub preset: String,
    pub params: Value,
    pub view: Option<Value>,
}

#[derive(Debug)]
pub enum StoreError {
    /// The database could not be opened or migrated.
    Open(String),
    /// A query failed.
    Query(sqlx::Error),
    /// A stored record does not parse (it was written by something else).
    Corrupt(String),
}

impl std::fmt::Display for StoreError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StoreError::Open(m) => write!(f, "cannot open the store: {m}"),
            StoreError::Query(e) => write!(f, "store query failed: {e}"),
            StoreError::Corrupt(m) => write!(f, "a stored record is corrupt: {m}"),
        }
    }
}

impl std::error::Error for StoreError {}

impl From<sqlx::Error> for StoreError {
    fn from(e: sqlx::Error) -> Self {
        StoreError::Query(e)
    }
}

#[derive(Clone)]
enum Backend {
    Sqlite(SqlitePool),
    Postgres(PgPool),
}

/// Runs the same code on whichever pool the store has (each arm compiles for its own driver).
macro_rules! on_pool {
    ($store:expr, |$pool:ident| $body:expr) => {
        match &$store.backend {
            Backend::Sqlite($pool) => $body,
            Backend::Postgres($pool) => $body,
        }
    };
}

mod lesson;
mod live;
pub use live::{CHANNEL as LIVE_CHANNEL, LiveRow, now_ms};

#[derive(Clone)]
pub struct Store {
    backend: Backend,
}

/// How long a request waits for the store (a connection, or a locked SQLite file) before the
/// answer is a 503: well inside the request's own time limit, so the 503 is what the client gets.
pub const STORE_WAIT: Duration = Duration::from_secs(2);

impl Store {
    /// Opens `url`: `postgres://…` for PostgreSQL; `sqlite://PATH` or a plain path for SQLite (the
    /// file and its folder are created). Runs the migrations.
    pub async fn open(url: &str) -> Result<Store, StoreError> {
        let backend = if url.starts_with("postgres://") || url.starts_with("postgresql://") {
            let opts = PgConnectOptions::from_str(url)
                .map_err(|e| StoreError::Open(e.to_string()))?
                .disable_statement_logging();
            let pool = PgPoolOptions::new()
                .max_connections(16)
                .acquire_timeout(STORE_WAIT)
                .connect_with(opts)
                .await
                .map_err(|e| StoreError::Open(format!("{url}: {e}")))?;
            Backend::Postgres(pool)
        } else {
            let path = url.strip_prefix("sqlite://").unwrap_or(url);
            if let Some(dir) = Path::new(path)
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
            {
                std::fs::create_dir_all(dir)
                    .map_err(|e| StoreError::Open(format!("{}: {e}", dir.display())))?;
            }
            // WAL with synchronous=FULL: a save is answered only after it is on disk.
            let opts = SqliteConnectOptions::new()
                .filename(path)
                .create_if_missing(true)
                .journal_mode(SqliteJournalMode::Wal)
                .synchronous(SqliteSynchronous::Full)
                .busy_timeout(STORE_WAIT)
                .disable_statement_logging();
            let pool = SqlitePoolOptions::new()
                .max_connections(4)
                .acquire_timeout(STORE_WAIT)
                .connect_with(opts)
                .await
                .map_err(|e| StoreError::Open(format!("{path}: {e}")))?;
            Backend::Sqlite(pool)
        };
        let store = Store { backend };
        store.migrate().await?;
        Ok(store)
    }

    /// Which backend, for the log.
    pub fn kind(&self) -> &'static str {
        match self.backend {
            Backend::Sqlite(_) => "sqlite",
            Backend::Postgres(_) => "postgres",
        }
    }

    async fn migrate(&self) -> Result<(), StoreError> {
        match &self.backend {
            Backend::Sqlite(pool) => migrations::run_sqlite(pool).await,
            Backend::Postgres(pool) => migrations::run_postgres(pool).await,
        }
    }

    /// Whether the store takes a write now (a reachable server, a disk with room): it writes its
    /// one readiness row.
    pub async fn ready(&self) -> Result<(), StoreError> {
        on_pool!(self, |pool| sqlx::query(
            "INSERT INTO readiness (id, checked_at) VALUES (1, $1) \
             ON CONFLICT (id) DO UPDATE SET checked_at = excluded.checked_at",
        )
        .bind(id::now_rfc3339())
        .execute(pool)
        .await
        .map(drop)?);
        Ok(())
    }

    /// Closes every connection (SQLite then checkpoints its write-ahead log and removes it).
    pub async fn close(&self) {
        on_pool!(self, |pool| pool.close().await)
    }

    /// Saves a new, immutable record under a fresh random id.
    pub async fn save(&self, c: NewConfig) -> Result<Config, StoreError> {
        let params = c.params.to_string();
        let view = c.view.as_ref().map(Value::to_string);
        let created_at = id::now_rfc3339();
        // A fresh 72-bit id cannot realistically collide; if it ever does, draw again.
        for _ in 0..4 {
            let id = new_id();
            // `$N` placeholders: PostgreSQL's, and SQLite reads them as parameters bound by index.
            let inserted = on_pool!(self, |pool| sqlx::query(
                "INSERT INTO configs (id, name, note, preset, params, view, created_at) \
                 VALUES ($1, $2, $3, $4, $5, $6, $7) ON CONFLICT (id) DO NOTHING",
            )
            .bind(&id)
            .bind(&c.name)
            .bind(&c.note)
            .bind(&c.preset)
            .bind(&params)
            .bind(&view)
            .bind(&created_at)
            .execute(pool)
            .await?
            .rows_affected());
            if inserted == 1 {
                return Ok(Config {
                    id,
                    name: c.name,
                    note: c.note,
                    preset: c.preset,
                    params: c.params,
                    view: c.view,
                    created_at,
                });
            }
        }
        Err(StoreError::Corrupt("four id collisions in a row".into()))
    }

    /// The record with this id, if any.
    pub async fn get(&self, id: &str) -> Result<Option<Config>, StoreError> {
        let row = on_pool!(self, |pool| sqlx::query(
            "SELECT id, name, note, preset, params, view, created_at FROM configs WHERE id = $1"
        )
        .bind(id)
        .fetch_optional(pool)
        .await?
        .map(|r| read_row(&r)));
        row.transpose()
    }
}

fn read_row<R: Row>(r: &R) -> Result<Config, StoreError>
where
    for<'a> &'a str: sqlx::ColumnIndex<R>,
    for<'a> String: sqlx::Decode<'a, R::Database> + sqlx::Type<R::Database>,
    for<'a> Option<String>: sqlx::Decode<'a, R::Database> + sqlx::Type<R::Database>,
{
    let text = |col: &str| -> Result<String, StoreError> { Ok(r.try_get::<String, _>(col)?) };
    let json =
        |s: &str| serde_json::from_str::<Value>(s).map_err(|e| StoreError::Corrupt(e.to_string()));
    let view: Option<String> = r.try_get("view")?;
    Ok(Config {
        id: text("id")?,
        name: text("name")?,
        note: r.try_get("note")?,
        preset: text("preset")?,
        params: json(&text("params")?)?,
        view: view.as_deref().map(json).transpose()?,
        created_at: text("created_at")?,
    })
}
