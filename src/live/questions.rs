//! A live session's questions: the presenter asks one (its computed answer worked out by the
//! core for the engine on screen), each follower answers once (again replaces it) while it is
//! open, the presenter reads the count, closes it and reveals the answer. Answers are in the
//! store, so a reload of the presenter's page and every instance see the same count; what
//! followers see of the question travels with the session's state (`Snapshot::question`).

use serde::Serialize;
use serde_json::Value;
use std::sync::Arc;
use std::time::{Duration, Instant};
use utoipa::ToSchema;

use super::{Asked, Live, LiveError, Session, Snapshot, parse};
use crate::store::new_id;
use stirling_lab::api::lesson::{self, Answer, Count, Question};
use stirling_lab::api::live::CheckedState;

/// Most questions one session asks.
pub const MAX_QUESTIONS: i64 = 200;
/// Most followers of one session who may answer (each phone's identity).
pub const MAX_ANSWERERS: i64 = 5_000;
/// Answers one follower may send in `ANSWER_WINDOW` (changing their mind included), per instance.
pub const ANSWER_RATE: u32 = 10;
const ANSWER_WINDOW: Duration = Duration::from_secs(10);

/// `GET /api/live/{code}/questions/{qid}`: how the class answered.
#[derive(Debug, Serialize, ToSchema)]
pub struct Tally {
    pub question_id: String,
    /// The question with its answer (a computed one worked out for the engine it was asked of).
    #[serde(flatten)]
    pub question: Question,
    /// Whether it takes answers.
    pub open: bool,
    /// Whether its answer is shown to the followers.
    pub revealed: bool,
    /// How many answered, and the tally (choices) or the histogram (numbers).
    #[serde(flatten)]
    pub count: Count,
}

fn asked(qid: &str, q: &Question, step: Option<i64>, open: bool, revealed: bool) -> Asked {
    Asked {
        question_id: qid.to_string(),
        question: Question {
            answer: q.answer.filter(|_| revealed),
            ..q.clone()
        },
        step,
        open,
        revealed,
        conceals: q.answer.and_then(|a| a.computed),
    }
}

fn stored(body: &str) -> Result<Question, LiveError> {
    serde_json::from_str(body).map_err(|e| {
        LiveError::Store(crate::store::StoreError::Corrupt(format!(
            "a stored question: {e}"
        )))
    })
}

impl Live {
    /// Shows `q` to the session's followers here at once, and (through the store) everywhere.
    async fn show(&self, session: &Session, code: &str, q: &Asked) -> Result<(), LiveError> {
        let json: Arc<str> = serde_json::to_string(q)
            .expect("a question serializes")
            .into();
        let Some(seq) = self.store.live_show_question(code, &json).await? else {
            return Err(LiveError::Ended("ended".into()));
        };
        let seq = u64::try_from(seq).unwrap_or(0);
        session.tx.send_if_modified(|s| {
            if seq > s.seq && s.ended.is_none() {
                *s = Arc::new(Snapshot {
                    seq,
                    state: s.state.clone(),
                    question: Some((json, q.revealed)),
                    ended: None,
                });
                true
            } else {
                false
            }
        });
        Ok(())
    }

    /// A follower of the session who may answer: its new identity.
    pub async fn answerer(&self, code: &str) -> Result<String, LiveError> {
        let session = self.session(code).await?;
        if let Some(why) = session.tx.borrow().ended.clone() {
            return Err(LiveError::Ended(why));
        }
        let code = parse(code).ok_or(LiveError::NotFound)?;
        let id = super::code::token();
        if !self.store.answerer_add(&code, &id, MAX_ANSWERERS).await? {
            return Err(LiveError::Conflict(format!(
                "this session has its {MAX_ANSWERERS} answering followers already"
            )));
        }
        Ok(id)
    }

    /// Asks `q` (checked by the core): its answer, if computed, worked out for the engine shown
    /// now; the question's id.
    pub async fn ask(
        &self,
        code: &str,
        token: Option<&str>,
        q: Question,
    ) -> Result<String, LiveError> {
        let (session, code) = self.presenting(code, token).await?;
        if self.store.questions_asked(&code).await? >= MAX_QUESTIONS {
            return Err(LiveError::Conflict(format!(
                "this session has asked its {MAX_QUESTIONS} questions"
            )));
        }
        let state_json = session.tx.borrow().state.clone();
        let state: CheckedState = serde_json::from_str(&state_json).map_err(|e| {
            LiveError::Store(crate::store::StoreError::Corrupt(format!(
                "a stored state: {e}"
            )))
        })?;
        let q = lesson::resolve(q, &state).map_err(LiveError::Invalid)?;
        let step = state.lesson.as_ref().map(|l| l.step as i64);
        let qid = new_id();
        let body = serde_json::to_string(&q).expect("a question serializes");
        self.store.question_add(&code, &qid, &body, step).await?;
        self.show(&session, &code, &asked(&qid, &q, step, true, false))
            .await?;
        Ok(qid)
    }

    /// Records `follower_id`'s answer to `qid` (again: replaces it).
    pub async fn answer(
        &self,
        code: &str,
        qid: &str,
        follower_id: &str,
        body: Value,
    ) -> Result<(), LiveError> {
        let session = self.session(code).await?;
        if let Some(why) = session.tx.borrow().ended.clone() {
            return Err(LiveError::Ended(why));
        }
        let code = parse(code).ok_or(LiveError::NotFound)?;
        {
            let mut rate = session.answer_rate.lock().expect("rate lock");
            let now = Instant::now();
            let (since, n) = rate.entry(follower_id.to_string()).or_insert((now, 0));
            if now.duration_since(*since) >= ANSWER_WINDOW {
                (*since, *n) = (now, 0);
            }
            if *n >= ANSWER_RATE {
                let wait = ANSWER_WINDOW.saturating_sub(now.duration_since(*since));
                return Err(LiveError::TooFast(wait.as_secs().max(1)));
            }
            *n += 1;
            // The map holds only followers answering in this window.
            if rate.len() > 4 * MAX_ANSWERERS as usize {
                rate.retain(|_, (s, _)| now.duration_since(*s) < ANSWER_WINDOW);
            }
        }
        let Some(row) = self.store.question_get(&code, qid).await? else {
            return Err(LiveError::Unknown(
                "no question of this session has this id",
            ));
        };
        if !self.store.answerer_known(&code, follower_id).await? {
            return Err(LiveError::Unknown(
                "no follower of this session has this id (POST /api/live/{code}/followers gives one)",
            ));
        }
        if !row.open {
            return Err(LiveError::Conflict(
                "this question is closed: it takes no more answers".into(),
            ));
        }
        let q = stored(&row.body)?;
        let a = lesson::check_answer(&q, body).map_err(LiveError::Invalid)?;
        let json = serde_json::to_string(&a).expect("an answer serializes");
        if !self
            .store
            .answer_put(&code, qid, follower_id, &json)
            .await?
        {
            return Err(LiveError::Conflict(
                "this question is closed: it takes no more answers".into(),
            ));
        }
        Ok(())
    }

    /// How the class answered `qid`.
    pub async fn tally(
        &self,
        code: &str,
        token: Option<&str>,
        qid: &str,
    ) -> Result<Tally, LiveError> {
        let session = self.session(code).await?;
        Self::authorize(&session, token)?;
        let code = parse(code).ok_or(LiveError::NotFound)?;
        let Some(row) = self.store.question_get(&code, qid).await? else {
            return Err(LiveError::Unknown(
                "no question of this session has this id",
            ));
        };
        let q = stored(&row.body)?;
        let answers: Vec<Answer> = self
            .store
            .answers(&code, qid)
            .await?
            .iter()
            .filter_map(|a| serde_json::from_str(a).ok())
            .collect();
        // The answer marked on the histogram (its range stretched to it) only once it is shown.
        let count = lesson::count(&q, &answers, row.revealed);
        Ok(Tally {
            question_id: qid.to_string(),
            question: q,
            open: row.open,
            revealed: row.revealed,
            count,
        })
    }

    /// Closes `qid` (no more answers) or reveals its answer to the followers (closing it too).
    pub async fn settle(
        &self,
        code: &str,
        token: Option<&str>,
        qid: &str,
        reveal: bool,
    ) -> Result<(), LiveError> {
        let (session, code) = self.presenting(code, token).await?;
        let Some(row) = self.store.question_get(&code, qid).await? else {
            return Err(LiveError::Unknown(
                "no question of this session has this id",
            ));
        };
        let q = stored(&row.body)?;
        if reveal && q.answer.is_none() {
            return Err(LiveError::Conflict(
                "this question was asked without an answer: there is none to reveal".into(),
            ));
        }
        let revealed = row.revealed || reveal;
        self.store.question_set(&code, qid, false, revealed).await?;
        self.show(&session, &code, &asked(qid, &q, row.step, false, revealed))
            .await
    }
}
