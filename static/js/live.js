// Live sessions on the page. The presenter's side starts a session, publishes every change of the
// state (one request in flight, the latest state next: a drag sends what it can and ends on the
// final value) and shows how many follow. The follower's side receives the states as server-sent
// events and applies them while following; it can explore on its own and follow again, says when
// it is reconnecting (the browser reconnects by itself, and the server sends the latest state
// again), and says when the session has ended.

import { bodyOf as json, createRequester } from "./api.js";

const KEY = "stirling-live"; // this tab's session as presenter: {code, url, token}
const STATUS_EVERY_MS = 2000;
const RETRY_MS = 2000; // after a refused stream, before this page opens it again

/**
 * The presenter: `state()` is the body to publish; `onChange(session | null)` is told when a
 * session starts, its follower count changes, or it ends.
 */
export function createPresenter({ state, onChange, onError }) {
  let session = JSON.parse(sessionStorage.getItem(KEY) ?? "null");
  let followers = 0;
  let timer = null;
  const publisher = createRequester(
    async (body) => {
      const res = await fetch(`/api/live/${session.code}`, {
        method: "PUT",
        headers: { "content-type": "application/json", authorization: `Bearer ${session.token}` },
        body: JSON.stringify(body),
      });
      return res.status === 204 ? { ok: true, body: null } : { ok: false, body: await json(res) };
    },
    () => {},
    (err) => {
      onError(err);
      // Ended elsewhere (idle, another tab): stop presenting.
      if (/ended|no live session/.test(err.error ?? "")) stop();
    },
  );

  function stop() {
    clearInterval(timer);
    timer = null;
    session = null;
    sessionStorage.removeItem(KEY);
    onChange(null);
  }

  async function poll() {
    if (!session) return;
    try {
      const res = await fetch(`/api/live/${session.code}`, { headers: { accept: "application/json" } });
      if (res.status === 404) return stop();
      if (!res.ok) return;
      const s = await res.json();
      if (s.ended) return stop();
      if (s.followers !== followers) {
        followers = s.followers;
        onChange({ ...session, followers });
      }
    } catch {
      // Offline for a moment: the count waits.
    }
  }

  function watch() {
    clearInterval(timer);
    timer = setInterval(poll, STATUS_EVERY_MS);
    poll();
  }

  if (session) {
    onChange({ ...session, followers });
    watch();
  }

  return {
    get session() {
      return session && { ...session, followers };
    },
    async start() {
      // One session a tab: starting again is the session running.
      if (session) return session;
      const res = await fetch("/api/live", {
        method: "POST",
        headers: { "content-type": "application/json", accept: "application/json" },
        body: JSON.stringify(state()),
      });
      const body = await json(res);
      if (res.status !== 201) throw new Error(body.error);
      session = { code: body.code, url: new URL(body.url, location.origin).href, token: body.presenter_token, idle: body.idle_timeout_s };
      sessionStorage.setItem(KEY, JSON.stringify(session));
      followers = 0;
      onChange({ ...session, followers });
      watch();
      return session;
    },
    /** Sends the state now (the latest wins while one is in flight). */
    publish() {
      if (session) publisher.request(state());
    },
    async end() {
      if (!session) return;
      const { code, token } = session;
      stop();
      await fetch(`/api/live/${code}`, { method: "DELETE", headers: { authorization: `Bearer ${token}` } }).catch(() => {});
    },
  };
}

/**
 * The follower of session `code`: `apply(state)` shows a state received while following;
 * `onMode(mode, detail)` is told "following", "exploring", "reconnecting" or "ended" (detail: why);
 * `onQuestion(question)` is given each question asked, closed or revealed (while exploring too).
 */
export function createFollower({ code, apply, onMode, onQuestion = () => {} }) {
  let mode = "connecting";
  let latest = null; // the newest state received
  let exploring = false;
  let source = null;
  const set = (m, detail = "") => {
    mode = m;
    onMode(m, detail);
  };

  function connect() {
    source = new EventSource(`/api/live/${code}/events`);
    source.addEventListener("open", () => set(exploring ? "exploring" : "following"));
    source.addEventListener("state", (e) => {
      latest = JSON.parse(e.data);
      if (!exploring) apply(latest);
      if (mode === "reconnecting" || mode === "connecting") set(exploring ? "exploring" : "following");
    });
    for (const kind of ["question", "reveal"]) source.addEventListener(kind, (e) => onQuestion(JSON.parse(e.data)));
    source.addEventListener("end", (e) => {
      source.close();
      set("ended", JSON.parse(e.data).reason);
    });
    // The browser reconnects by itself (the server asks for a second's pause); it says so meanwhile.
    source.addEventListener("error", () => {
      if (mode === "ended") return;
      if (source.readyState === EventSource.CLOSED) {
        // Refused outright (the browser does not retry): ended if the session is gone, otherwise
        // (too many followers, a server restarting behind a proxy) this page tries again.
        set("reconnecting");
        fetch(`/api/live/${code}`)
          .then(async (r) => {
            const s = await json(r);
            if (r.status === 404) return set("ended", "no such session");
            if (s.ended) return set("ended", s.ended);
            throw new Error(s.error);
          })
          .catch(() => setTimeout(() => mode === "reconnecting" && connect(), RETRY_MS));
      } else {
        set("reconnecting");
      }
    });
  }

  return {
    connect,
    get mode() {
      return mode;
    },
    /** Stops following (the page's own changes are the student's). */
    explore() {
      if (mode === "ended" || exploring) return;
      exploring = true;
      set("exploring");
    },
    /** Follows again: the newest state is shown at once. */
    follow() {
      if (mode === "ended") return;
      exploring = false;
      if (latest) apply(latest);
      set(source?.readyState === EventSource.OPEN ? "following" : "reconnecting");
    },
    get exploring() {
      return exploring;
    },
  };
}
