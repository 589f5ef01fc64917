// Talking to the server: at most one analysis request in flight; the latest wanted state always
// wins, and a response for a state that has since changed is dropped unseen.

export async function getJson(url) {
  const res = await fetch(url, { headers: { accept: "application/json" } });
  if (!res.ok) throw new Error(`${url}: ${res.status}`);
  return res.json();
}

/**
 * @param {(body: object) => void} onResult  called with the analysis for the newest state
 * @param {(err: {error: string, fields: object[]}) => void} onError
 */
export function createAnalyzer(onResult, onError) {
  let inFlight = false;
  let wanted = null; // { body, tag }
  let latestTag = 0;

  async function pump() {
    if (inFlight || !wanted) return;
    inFlight = true;
    const { body, tag } = wanted;
    wanted = null;
    try {
      const res = await fetch("/api/analysis", {
        method: "POST",
        headers: { "content-type": "application/json", accept: "application/json" },
        body: JSON.stringify(body),
      });
      const data = await res.json();
      if (tag === latestTag) {
        if (res.ok) onResult(data, tag);
        else onError(data, tag);
      }
    } catch (e) {
      if (tag === latestTag) onError({ error: `The server did not answer (${e.message}).`, fields: [] }, tag);
    } finally {
      inFlight = false;
      pump();
    }
  }

  return {
    /** Ask for the analysis of `body`; returns the tag its result will carry. */
    request(body) {
      latestTag += 1;
      wanted = { body, tag: latestTag };
      pump();
      return latestTag;
    },
  };
}
