//! Lessons (immutable, a new id on every save, like configurations) and a live session's
//! questions: who may answer (an identity per follower of the session), what was asked, and one
//! answer per follower and question. What followers see of the current question is kept on the
//! session's row beside its state, so that it reaches every instance's followers the way a state
//! does (the row's number goes up, PostgreSQL announces it).

use super::{Backend, Store, StoreError, id, new_id, now_ms};

/// A lesson as stored: its body is the core's checked `Lesson` as JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct LessonRow {
    pub id: String,
    pub body: String,
    pub created_at: String,
}

/// A question as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct QuestionRow {
    /// The core's checked `Question` (its answer computed), as JSON.
    pub body: String,
    /// The lesson step it was asked at, if any.
    pub step: Option<i64>,
    pub open: bool,
    pub revealed: bool,
}

impl Store {
    /// Saves a lesson under a fresh id; the id and the time.
    pub async fn lesson_save(&self, title: &str, body: &str) -> Result<LessonRow, StoreError> {
        let created_at = id::now_rfc3339();
        for _ in 0..4 {
            let id = new_id();
            let n = on_pool!(self, |pool| sqlx::query(
                "INSERT INTO lessons (id, title, body, created_at) VALUES ($1, $2, $3, $4) \
                 ON CONFLICT (id) DO NOTHING",
            )
            .bind(&id)
            .bind(title)
            .bind(body)
            .bind(&created_at)
            .execute(pool)
            .await?
            .rows_affected());
            if n == 1 {
                return Ok(LessonRow {
                    id,
                    body: body.to_string(),
                    created_at,
                });
            }
        }
        Err(StoreError::Corrupt(
            "four lesson id collisions in a row".into(),
        ))
    }

    pub async fn lesson_get(&self, id: &str) -> Result<Option<LessonRow>, StoreError> {
        let row: Option<(String, String, String)> = on_pool!(self, |pool| sqlx::query_as(
            "SELECT id, body, created_at FROM lessons WHERE id = $1"
        )
        .bind(id)
        .fetch_optional(pool)
        .await?);
        Ok(row.map(|(id, body, created_at)| LessonRow {
            id,
            body,
            created_at,
        }))
    }

    /// Records a follower of `code` who may answer; `false` when the session has `max` already.
    pub async fn answerer_add(
        &self,
        code: &str,
        follower_id: &str,
        max: i64,
    ) -> Result<bool, StoreError> {
        let n: i64 = on_pool!(self, |pool| sqlx::query_scalar(
            "SELECT COUNT(*) FROM live_answerers WHERE code = $1"
        )
        .bind(code)
        .fetch_one(pool)
        .await?);
        if n >= max {
            return Ok(false);
        }
        on_pool!(self, |pool| sqlx::query(
            "INSERT INTO live_answerers (code, follower_id, created_ms) VALUES ($1, $2, $3)"
        )
        .bind(code)
        .bind(follower_id)
        .bind(now_ms())
        .execute(pool)
        .await
        .map(drop)?);
        Ok(true)
    }

    pub async fn answerer_known(&self, code: &str, follower_id: &str) -> Result<bool, StoreError> {
        let n: i64 = on_pool!(self, |pool| sqlx::query_scalar(
            "SELECT COUNT(*) FROM live_answerers WHERE code = $1 AND follower_id = $2"
        )
        .bind(code)
        .bind(follower_id)
        .fetch_one(pool)
        .await?);
        Ok(n > 0)
    }

    /// How many questions `code` has asked.
    pub async fn questions_asked(&self, code: &str) -> Result<i64, StoreError> {
        Ok(on_pool!(self, |pool| sqlx::query_scalar(
            "SELECT COUNT(*) FROM live_questions WHERE code = $1"
        )
        .bind(code)
        .fetch_one(pool)
        .await?))
    }

    /// Records a question asked in `code`, open.
    pub async fn question_add(
        &self,
        code: &str,
        qid: &str,
        body: &str,
        step: Option<i64>,
    ) -> Result<(), StoreError> {
        on_pool!(self, |pool| sqlx::query(
            "INSERT INTO live_questions (code, qid, body, step, open, revealed, created_ms) \
             VALUES ($1, $2, $3, $4, 1, 0, $5)"
        )
        .bind(code)
        .bind(qid)
        .bind(body)
        .bind(step)
        .bind(now_ms())
        .execute(pool)
        .await
        .map(drop)?);
        Ok(())
    }

    pub async fn question_get(
        &self,
        code: &str,
        qid: &str,
    ) -> Result<Option<QuestionRow>, StoreError> {
        let row: Option<(String, Option<i64>, i64, i64)> = on_pool!(self, |pool| sqlx::query_as(
            "SELECT body, step, open, revealed FROM live_questions WHERE code = $1 AND qid = $2"
        )
        .bind(code)
        .bind(qid)
        .fetch_optional(pool)
        .await?);
        Ok(row.map(|(body, step, open, revealed)| QuestionRow {
            body,
            step,
            open: open != 0,
            revealed: revealed != 0,
        }))
    }

    /// Closes (`open` false) or reveals a question.
    pub async fn question_set(
        &self,
        code: &str,
        qid: &str,
        open: bool,
        revealed: bool,
    ) -> Result<(), StoreError> {
        on_pool!(self, |pool| sqlx::query(
            "UPDATE live_questions SET open = $3, revealed = $4 WHERE code = $1 AND qid = $2"
        )
        .bind(code)
        .bind(qid)
        .bind(i64::from(open))
        .bind(i64::from(revealed))
        .execute(pool)
        .await
        .map(drop)?);
        Ok(())
    }

    /// Shows `question` (JSON) to the followers of a session that has not ended: its new number,
    /// or `None`.
    pub async fn live_show_question(
        &self,
        code: &str,
        question: &str,
    ) -> Result<Option<i64>, StoreError> {
        let seq: Option<i64> = on_pool!(self, |pool| sqlx::query_scalar(
            "UPDATE live_sessions SET question = $2, seq = seq + 1, updated_ms = $3 \
             WHERE code = $1 AND ended IS NULL RETURNING seq"
        )
        .bind(code)
        .bind(question)
        .bind(now_ms())
        .fetch_optional(pool)
        .await?);
        if seq.is_some() {
            self.live_announce(code).await?;
        }
        Ok(seq)
    }

    /// Records (or replaces) `follower_id`'s answer while the question is open; `false` when it
    /// is closed (or was never asked).
    pub async fn answer_put(
        &self,
        code: &str,
        qid: &str,
        follower_id: &str,
        answer: &str,
    ) -> Result<bool, StoreError> {
        let n = on_pool!(self, |pool| sqlx::query(
            "INSERT INTO live_answers (code, qid, follower_id, answer, updated_ms) \
             SELECT $1, $2, $3, $4, $5 WHERE EXISTS \
             (SELECT 1 FROM live_questions WHERE code = $1 AND qid = $2 AND open = 1) \
             ON CONFLICT (code, qid, follower_id) \
             DO UPDATE SET answer = excluded.answer, updated_ms = excluded.updated_ms"
        )
        .bind(code)
        .bind(qid)
        .bind(follower_id)
        .bind(answer)
        .bind(now_ms())
        .execute(pool)
        .await?
        .rows_affected());
        Ok(n > 0)
    }

    /// Every answer to a question (JSON each).
    pub async fn answers(&self, code: &str, qid: &str) -> Result<Vec<String>, StoreError> {
        Ok(on_pool!(self, |pool| sqlx::query_scalar(
            "SELECT answer FROM live_answers WHERE code = $1 AND qid = $2"
        )
        .bind(code)
        .bind(qid)
        .fetch_all(pool)
        .await?))
    }
}
