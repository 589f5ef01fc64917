//! Live sessions: a teacher's page publishes its state, every follower's page receives it.
//!
//! Each session known to this instance has a `tokio::sync::watch` channel holding its latest
//! snapshot. A watch keeps one value, so a follower that reads slowly simply skips to the newest
//! state when it reads again: nothing queues, and no follower slows the teacher or another
//! follower. The store holds the session (its token's hash, the last state and its number), so a
//! follower that reconnects — to this instance or another — gets the latest state; with
//! PostgreSQL each change is announced with `NOTIFY` and every instance's listener passes it to
//! its own followers. Sessions end when the presenter says so, or after `idle` without a publish.

mod code;

use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::watch;
use utoipa::ToSchema;

use crate::store::{LiveRow, Store, StoreError, now_ms};
pub use code::{display, parse};
use stirling_lab::analysis::design::Figure;
use stirling_lab::api::lesson::Question;
use stirling_lab::api::live::CheckedState;

mod questions;
pub use questions::{ANSWER_RATE, Tally};

/// How long a session lives without a publish before it ends, unless `--live-idle-secs` says otherwise.
pub const IDLE: Duration = Duration::from_secs(2 * 3600);
/// How often an idle follower's stream carries a heartbeat (a comment line), so that proxies keep
/// it open and a dead connection is noticed.
pub const HEARTBEAT: Duration = Duration::from_secs(15);
/// How long a follower waits before reconnecting after its connection dropped (the SSE `retry`).
pub const RECONNECT: Duration = Duration::from_secs(1);
/// Sessions running at once, over every instance; beyond, starting one is a 503.
pub const MAX_SESSIONS: i64 = 1_000;
/// Followers on one instance, over every session; beyond, following is a 503.
pub const MAX_FOLLOWERS: usize = 20_000;
/// How often each instance records its followers for the presenters' totals.
const PRESENCE_EVERY: Duration = Duration::from_secs(2);
/// Ended sessions are remembered this long (their link says "ended"), then forgotten.
const FORGET_AFTER: Duration = Duration::from_secs(7 * 24 * 3600);
/// A session without followers here is dropped from memory after this long (the store keeps it).
const EVICT_AFTER: Duration = Duration::from_secs(600);

#[derive(Clone, Copy, Debug)]
pub struct LiveOptions {
    pub idle: Duration,
    pub heartbeat: Duration,
}

impl Default for LiveOptions {
    fn default() -> Self {
        LiveOptions {
            idle: IDLE,
            heartbeat: HEARTBEAT,
        }
    }
}

/// What a follower is sent: the state numbered `seq` and the question asked now, or that the
/// session ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub seq: u64,
    /// The state as JSON (the core's `CheckedState`).
    pub state: Arc<str>,
    /// The question its followers see now, as JSON (`Asked`), and whether its answer is shown.
    pub question: Option<(Arc<str>, bool)>,
    /// Why it ended, if it has.
    pub ended: Option<String>,
}

/// A question as its session's followers see it: without its answer until it is revealed.
#[derive(Debug, Clone, Serialize, serde::Deserialize, ToSchema)]
pub struct Asked {
    pub question_id: String,
    /// The question as asked; its answer only once revealed.
    #[serde(flatten)]
    pub question: Question,
    /// The lesson step it was asked at, if a lesson is presented.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<i64>,
    /// Whether it takes answers.
    pub open: bool,
    /// Whether its answer is shown.
    pub revealed: bool,
    /// The figure of the analysis its answer is, when computed (the value stays hidden until the
    /// reveal; a page hides what shows that figure meanwhile).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<String>)]
    pub conceals: Option<Figure>,
}

/// A new session, as `POST /api/live` answers.
#[derive(Debug, Serialize, ToSchema)]
pub struct Started {
    /// The code to type or share, as shown (`ABCDE-FGHJK`); any case, with or without the hyphen.
    pub code: String,
    /// Send as `Authorization: Bearer …` to publish or end; shown to no one else.
    pub presenter_token: String,
    /// The followers' page.
    pub url: String,
    /// A session not published to for this long ends.
    pub idle_timeout_s: u64,
}

/// A session's state now, as `GET /api/live/{code}` answers.
#[derive(Debug, Serialize, ToSchema)]
pub struct Status {
    pub code: String,
    pub url: String,
    /// Followers connected now, over every instance (others' counts lag by a few seconds).
    pub followers: u64,
    /// How many states have been published.
    pub seq: u64,
    /// Why it ended, or null while it runs.
    pub ended: Option<String>,
    pub idle_timeout_s: u64,
    /// The latest state.
    #[schema(value_type = Object)]
    pub state: serde_json::Value,
}

#[derive(Debug)]
pub enum LiveError {
    /// No session has this code (or it is malformed).
    NotFound,
    /// The session has ended; why.
    Ended(String),
    /// No presenter token was sent.
    NoToken,
    /// The token sent is not this session's.
    WrongToken,
    /// Too many sessions or followers now.
    Full(&'static str),
    /// A bound of the session is reached, or the request does not fit its state (409): why.
    Conflict(String),
    /// No question, or no answering follower, has this id here (404): which.
    Unknown(&'static str),
    /// Refused by the core: every problem named (422).
    Invalid(stirling_lab::api::ApiError),
    /// This follower answers faster than answers are taken (429): seconds to wait.
    TooFast(u64),
    Store(StoreError),
}

impl From<StoreError> for LiveError {
    fn from(e: StoreError) -> Self {
        LiveError::Store(e)
    }
}

struct Session {
    token_hash: String,
    /// Answers taken from each follower here in the current window: (window start, count).
    answer_rate: Mutex<HashMap<String, (Instant, u32)>>,
    tx: watch::Sender<Arc<Snapshot>>,
    followers: AtomicUsize,
    /// When a follower last joined or left here, or the session was last loaded.
    touched: Mutex<Instant>,
}

pub struct Live {
    store: Store,
    opts: LiveOptions,
    /// This process, among the instances sharing a PostgreSQL store.
    instance: String,
    sessions: Mutex<HashMap<String, Arc<Session>>>,
    followers: AtomicUsize,
    closing: watch::Sender<bool>,
}

/// Counts a follower while its stream lives.
pub struct Following {
    session: Arc<Session>,
    live: Arc<Live>,
}

impl Drop for Following {
    fn drop(&mut self) {
        self.session.followers.fetch_sub(1, Ordering::Relaxed);
        self.live.followers.fetch_sub(1, Ordering::Relaxed);
        *self.session.touched.lock().expect("session lock") = Instant::now();
    }
}

fn hash(token: &str) -> String {
    Sha256::digest(token.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Equal strings, compared in a time that does not depend on where they differ.
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes()
            .zip(b.bytes())
            .fold(0u8, |acc, (x, y)| acc | (x ^ y))
            == 0
}

fn snapshot(r: &LiveRow) -> Snapshot {
    Snapshot {
        seq: u64::try_from(r.seq).unwrap_or(0),
        state: r.state.as_str().into(),
        question: r.question.as_deref().map(|q| {
            let revealed = serde_json::from_str::<Asked>(q).is_ok_and(|a| a.revealed);
            (q.into(), revealed)
        }),
        ended: r.ended.clone(),
    }
}

impl Live {
    pub fn new(store: Store, opts: LiveOptions) -> Arc<Live> {
        let mut bytes = [0u8; 8];
        getrandom::fill(&mut bytes).expect("the operating system provides randomness");
        Arc::new(Live {
            store,
            opts,
            instance: bytes.iter().map(|b| format!("{b:02x}")).collect(),
            sessions: Mutex::new(HashMap::new()),
            followers: AtomicUsize::new(0),
            closing: watch::channel(false).0,
        })
    }

    pub fn options(&self) -> LiveOptions {
        self.opts
    }

    /// Starts the background work: ending idle sessions, recording followers, and (PostgreSQL)
    /// relaying the other instances' changes.
    pub fn start(self: &Arc<Self>) {
        let live = self.clone();
        tokio::spawn(async move { live.housekeeping().await });
        if let Some(pool) = self.store.postgres().cloned() {
            let live = self.clone();
            tokio::spawn(async move { live.relay(pool).await });
        }
    }

    /// Ends every follower's stream (the server is stopping; they reconnect elsewhere or later).
    pub fn close(&self) {
        self.closing.send_replace(true);
    }

    pub fn closing(&self) -> watch::Receiver<bool> {
        self.closing.subscribe()
    }

    pub async fn create(&self, state: &CheckedState) -> Result<Started, LiveError> {
        if self.store.live_running().await? >= MAX_SESSIONS {
            return Err(LiveError::Full("live sessions"));
        }
        let state = serde_json::to_string(state).expect("a checked state serializes");
        let token = code::token();
        let token_hash = hash(&token);
        for _ in 0..4 {
            let code = code::new_code();
            if self.store.live_create(&code, &token_hash, &state).await? {
                let row = LiveRow {
                    code: code.clone(),
                    token_hash: token_hash.clone(),
                    state: state.clone(),
                    seq: 0,
                    updated_ms: now_ms(),
                    ended: None,
                    question: None,
                };
                self.remember(&row);
                return Ok(Started {
                    url: format!("/live/{code}"),
                    code: display(&code),
                    presenter_token: token,
                    idle_timeout_s: self.opts.idle.as_secs(),
                });
            }
        }
        Err(LiveError::Store(StoreError::Corrupt(
            "four live-session code collisions in a row".into(),
        )))
    }

    fn remember(&self, row: &LiveRow) -> Arc<Session> {
        let mut map = self.sessions.lock().expect("sessions lock");
        map.entry(row.code.clone())
            .or_insert_with(|| {
                Arc::new(Session {
                    token_hash: row.token_hash.clone(),
                    answer_rate: Mutex::new(HashMap::new()),
                    tx: watch::channel(Arc::new(snapshot(row))).0,
                    followers: AtomicUsize::new(0),
                    touched: Mutex::new(Instant::now()),
                })
            })
            .clone()
    }

    /// The session, from memory or the store; its latest row read from the store when it was
    /// not in memory.
    async fn session(&self, code: &str) -> Result<Arc<Session>, LiveError> {
        let code = parse(code).ok_or(LiveError::NotFound)?;
        if let Some(s) = self.sessions.lock().expect("sessions lock").get(&code) {
            return Ok(s.clone());
        }
        let row = self
            .store
            .live_get(&code)
            .await?
            .ok_or(LiveError::NotFound)?;
        Ok(self.remember(&row))
    }

    fn authorize(session: &Session, token: Option<&str>) -> Result<(), LiveError> {
        let token = token.ok_or(LiveError::NoToken)?;
        if same(&hash(token), &session.token_hash) {
            Ok(())
        } else {
            Err(LiveError::WrongToken)
        }
    }

    /// The session, authorized, and running.
    async fn presenting(
        &self,
        code: &str,
        token: Option<&str>,
    ) -> Result<(Arc<Session>, String), LiveError> {
        let session = self.session(code).await?;
        Self::authorize(&session, token)?;
        if let Some(why) = session.tx.borrow().ended.clone() {
            return Err(LiveError::Ended(why));
        }
        Ok((session, parse(code).ok_or(LiveError::NotFound)?))
    }

    /// Publishes `state` (checked by the core) to every follower.
    pub async fn publish(
        &self,
        code: &str,
        token: Option<&str>,
        state: &CheckedState,
    ) -> Result<(), LiveError> {
        let (session, code) = self.presenting(code, token).await?;
        let json: Arc<str> = serde_json::to_string(state)
            .expect("a checked state serializes")
            .into();
        let Some(seq) = self.store.live_publish(&code, &json).await? else {
            // Ended meanwhile (on another instance, or idle): the store says why.
            let row = self.store.live_get(&code).await?;
            let why = row.and_then(|r| r.ended).unwrap_or_else(|| "ended".into());
            return Err(LiveError::Ended(why));
        };
        let seq = u64::try_from(seq).unwrap_or(0);
        // Two publishes racing (on two instances): the higher number wins everywhere.
        session.tx.send_if_modified(|s| {
            if seq > s.seq && s.ended.is_none() {
                *s = Arc::new(Snapshot {
                    seq,
                    state: json,
                    question: s.question.clone(),
                    ended: None,
                });
                true
            } else {
                false
            }
        });
        Ok(())
    }

    /// Ends the session: its followers are told, and it takes no more states.
    pub async fn end(&self, code: &str, token: Option<&str>) -> Result<(), LiveError> {
        let (_, code) = self.presenting(code, token).await?;
        self.store.live_end(&code, "ended by the presenter").await?;
        self.refresh(&code).await?;
        Ok(())
    }

    /// A follower: the session's snapshots (the latest first) while the returned guard lives.
    pub async fn follow(
        self: &Arc<Self>,
        code: &str,
    ) -> Result<(watch::Receiver<Arc<Snapshot>>, Following), LiveError> {
        let session = self.session(code).await?;
        if self.followers.fetch_add(1, Ordering::Relaxed) >= MAX_FOLLOWERS {
            self.followers.fetch_sub(1, Ordering::Relaxed);
            return Err(LiveError::Full("followers"));
        }
        session.followers.fetch_add(1, Ordering::Relaxed);
        *session.touched.lock().expect("session lock") = Instant::now();
        let rx = session.tx.subscribe();
        Ok((
            rx,
            Following {
                session,
                live: self.clone(),
            },
        ))
    }

    pub async fn status(&self, code: &str) -> Result<Status, LiveError> {
        let session = self.session(code).await?;
        let canonical = parse(code).ok_or(LiveError::NotFound)?;
        let here = session.followers.load(Ordering::Relaxed) as u64;
        let since = now_ms() - 3 * PRESENCE_EVERY.as_millis() as i64;
        let elsewhere = self
            .store
            .live_followers_elsewhere(&canonical, &self.instance, since)
            .await?;
        let snap = session.tx.borrow().clone();
        Ok(Status {
            code: display(&canonical),
            url: format!("/live/{canonical}"),
            followers: here + u64::try_from(elsewhere).unwrap_or(0),
            seq: snap.seq,
            ended: snap.ended.clone(),
            idle_timeout_s: self.opts.idle.as_secs(),
            state: serde_json::from_str(&snap.state).unwrap_or_default(),
        })
    }

    /// Whether the session exists, and why it ended if it has (for the followers' page).
    pub async fn lookup(&self, code: &str) -> Result<Option<Option<String>>, LiveError> {
        match self.session(code).await {
            Ok(s) => Ok(Some(s.tx.borrow().ended.clone())),
            Err(LiveError::NotFound) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// Reads the session from the store and passes a newer state (or its end) to the followers here.
    async fn refresh(&self, code: &str) -> Result<(), StoreError> {
        let Some(session) = self
            .sessions
            .lock()
            .expect("sessions lock")
            .get(code)
            .cloned()
        else {
            return Ok(());
        };
        let Some(row) = self.store.live_get(code).await? else {
            return Ok(());
        };
        let new = snapshot(&row);
        session.tx.send_if_modified(|s| {
            let newer = new.seq > s.seq || (new.ended.is_some() && s.ended.is_none());
            if newer {
                *s = Arc::new(new);
            }
            newer
        });
        Ok(())
    }

    /// Every few seconds: record this instance's followers; end idle sessions; forget sessions
    /// nobody here follows.
    async fn housekeeping(self: Arc<Self>) {
        let mut tick = tokio::time::interval(PRESENCE_EVERY);
        let mut closing = self.closing();
        let mut last_reap = Instant::now();
        let reap_every =
            (self.opts.idle / 4).clamp(Duration::from_millis(200), Duration::from_secs(30));
        loop {
            tokio::select! {
                _ = tick.tick() => {}
                _ = closing.changed() => return,
            }
            let counts: Vec<(String, i64)> = {
                let map = self.sessions.lock().expect("sessions lock");
                map.iter()
                    .map(|(c, s)| (c.clone(), s.followers.load(Ordering::Relaxed) as i64))
                    .filter(|(_, n)| *n > 0)
                    .collect()
            };
            if let Err(e) = self.store.live_presence(&self.instance, &counts).await {
                tracing::warn!(error = %e, "cannot record live followers");
            }
            if last_reap.elapsed() >= reap_every {
                last_reap = Instant::now();
                self.reap().await;
            }
        }
    }

    async fn reap(&self) {
        let now = now_ms();
        let idle_ms = self.opts.idle.as_millis() as i64;
        match self
            .store
            .live_end_idle(now - idle_ms, now - FORGET_AFTER.as_millis() as i64)
            .await
        {
            Ok(codes) => {
                for code in codes {
                    tracing::info!(%code, "live session ended: idle");
                    if let Err(e) = self.refresh(&code).await {
                        tracing::warn!(error = %e, "cannot refresh a live session");
                    }
                }
            }
            Err(e) => tracing::warn!(error = %e, "cannot end idle live sessions"),
        }
        self.sessions.lock().expect("sessions lock").retain(|_, s| {
            s.followers.load(Ordering::Relaxed) > 0
                || s.touched.lock().expect("session lock").elapsed() < EVICT_AFTER
        });
    }

    /// PostgreSQL: every change announced by any instance reaches the followers here. After the
    /// listener reconnects (it may have missed announcements), every session here is read again.
    async fn relay(self: Arc<Self>, pool: sqlx::PgPool) {
        let mut closing = self.closing();
        loop {
            let mut listener = match sqlx::postgres::PgListener::connect_with(&pool).await {
                Ok(l) => l,
                Err(e) => {
                    tracing::warn!(error = %e, "live relay: cannot connect; retrying");
                    tokio::time::sleep(Duration::from_secs(1)).await;
                    continue;
                }
            };
            if let Err(e) = listener.listen(crate::store::LIVE_CHANNEL).await {
                tracing::warn!(error = %e, "live relay: cannot listen; retrying");
                tokio::time::sleep(Duration::from_secs(1)).await;
                continue;
            }
            self.refresh_all().await;
            loop {
                let next = tokio::select! {
                    n = listener.try_recv() => n,
                    _ = closing.changed() => return,
                };
                match next {
                    Ok(Some(n)) => {
                        if let Err(e) = self.refresh(n.payload()).await {
                            tracing::warn!(error = %e, "live relay: cannot read a session");
                        }
                    }
                    // The connection was lost and is being re-established: catch up after.
                    Ok(None) => self.refresh_all().await,
                    Err(e) => {
                        tracing::warn!(error = %e, "live relay: listener failed; reconnecting");
                        break;
                    }
                }
            }
        }
    }

    async fn refresh_all(&self) {
        let codes: Vec<String> = self
            .sessions
            .lock()
            .expect("sessions lock")
            .keys()
            .cloned()
            .collect();
        for code in codes {
            if let Err(e) = self.refresh(&code).await {
                tracing::warn!(error = %e, "live relay: cannot read a session");
            }
        }
    }
}
