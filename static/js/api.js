// Asking for results: at most one request of a kind in flight, and the latest wanted state is
// always the next one sent. An answer for a state that has since changed is dropped unseen,
// except within one continuous gesture (a slider drag): there each answer is drawn as it comes,
// so the plots follow the thumb instead of waiting for the drag to end.

/**
 * @param {(body: object) => Promise<{ok: boolean, body: object}>} send computes one request
 * @param {(result: object, tag: number, body: object) => void} onResult called with the answer for
 *   the newest state (and the body it answers)
 * @param {(err: {error: string, fields: object[]}, tag: number, body: object) => void} onError
 */
export function createRequester(send, onResult, onError) {
  let inFlight = false;
  let wanted = null; // { body, tag, gesture }
  let latestTag = 0;
  let latestGesture = null;

  async function pump() {
    if (inFlight || !wanted) return;
    inFlight = true;
    const { body, tag, gesture } = wanted;
    wanted = null;
    try {
      const res = await send(body);
      const current = tag === latestTag || (gesture !== null && gesture === latestGesture);
      if (current) {
        if (res.ok) onResult(res.body, tag, body);
        else onError(res.body, tag, body);
      }
    } catch (e) {
      if (tag === latestTag) onError({ error: `The server did not answer (${e.message}).`, fields: [] }, tag, body);
    } finally {
      inFlight = false;
      pump();
    }
  }

  return {
    /**
     * Ask for `body`; returns the tag its result will carry. Requests that share a `gesture`
     * name (one slider's drag) may each be drawn; any other change drops older answers.
     */
    request(body, gesture = null) {
      latestTag += 1;
      latestGesture = gesture;
      wanted = { body, tag: latestTag, gesture };
      pump();
      return latestTag;
    },
    /** The tag of the newest request. */
    get latest() {
      return latestTag;
    },
  };
}

/** A response's JSON body, or (a body that is not JSON: a proxy's page) the error shape saying
 * what the server answered. */
export async function bodyOf(res) {
  try {
    return await res.json();
  } catch {
    return { error: `the server answered ${res.status}`, fields: [] };
  }
}

/** POSTs JSON to the server; resolves to {ok, status, body}. */
export async function postJson(url, body) {
  const res = await fetch(url, {
    method: "POST",
    headers: { "content-type": "application/json", accept: "application/json" },
    body: JSON.stringify(body),
  });
  return { ok: res.ok, status: res.status, body: await bodyOf(res) };
}

/** "error — field: reason; ..." for an API error body. */
export function describeError(err) {
  const fields = (err.fields ?? []).map((f) => `${f.field}: ${f.reason}`).join("; ");
  return fields ? `${err.error} — ${fields}` : err.error;
}
