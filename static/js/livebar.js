// Live sessions on the page (live.js does the talking): the presenter's bar and dialog (the
// session's code, link and QR code, how many follow), and a follower's bar (following, exploring
// on its own, reconnecting, ended).

import { $ } from "./dom.js";
import { createFollower, createPresenter } from "./live.js";
import { qrSvg } from "./qr.js";
import { copyButton } from "./share.js";

function liveBar(mode, words, buttons) {
  const bar = $("live-bar");
  bar.hidden = mode === "off";
  bar.dataset.mode = mode;
  document.body.dataset.live = mode;
  $("live-words").textContent = words;
  for (const id of ["live-explore", "live-follow", "live-show", "live-end"]) $(id).hidden = !buttons.includes(id);
}

function showLiveDialog() {
  $("live-error").hidden = true;
  $("live-copied").hidden = true;
  if (!$("live-dialog").open) $("live-dialog").showModal();
}

/** This page presenting: `body()` is the state its followers are sent; `onSession()` is told when
 * the session starts, its count changes or it ends. */
export function startPresenting(body, onSession = () => {}) {
  const presenter = createPresenter({
    state: body,
    onChange(s) {
      queueMicrotask(onSession);
      if (!s) {
        liveBar("off", "", []);
        $("present-live").hidden = false;
        $("present-bar-live").textContent = "Present live";
        if ($("live-dialog").open) $("live-dialog").close();
        return;
      }
      $("present-live").hidden = true;
      // The projector's bar: the session's link and code again, never a second session.
      $("present-bar-live").textContent = `Live ${s.code}`;
      const n = `${s.followers} following`;
      liveBar("presenting", `Live session ${s.code} · ${n}`, ["live-show", "live-end"]);
      $("live-followers").textContent = `${n} now.`;
      if ($("live-code").textContent !== s.code) {
        $("live-code").textContent = s.code;
        $("live-url").value = s.url;
        $("live-qr").replaceChildren(qrSvg(s.url, 320));
      }
    },
    // A value refused while typing is marked in its box already; other failures are said here.
    onError: (err) => {
      if (!err.fields?.length && $("live-dialog").open) {
        $("live-error").textContent = err.error;
        $("live-error").hidden = false;
      }
    },
  });
  $("present-live").addEventListener("click", async () => {
    if (presenter.session) return showLiveDialog();
    try {
      await presenter.start();
      showLiveDialog();
    } catch (e) {
      showLiveDialog();
      $("live-error").textContent = `The live session could not start: ${e.message}`;
      $("live-error").hidden = false;
    }
  });
  $("live-show").addEventListener("click", showLiveDialog);
  $("live-close").addEventListener("click", () => $("live-dialog").close());
  for (const id of ["live-end", "live-dialog-end"]) $(id).addEventListener("click", () => presenter.end());
  copyButton("live-copy", "live-url", "live-copied");
  return presenter;
}

const FOLLOW_WORDS = {
  connecting: ["Connecting to the live session %…", []],
  following: ["Following the live session % — this page shows what the presenter shows", ["live-explore"]],
  exploring: ["Exploring on your own; the live session % goes on", ["live-follow"]],
  reconnecting: ["Reconnecting to the live session %… (the page shows the last state received)", []],
  ended: ["The live session % has ended", []],
};

/**
 * A follower's page of `session` ({code, ended}): follows it, or shows how it ended with its last
 * state. `apply(state)` shows a state received; `onMode()` is told when the mode changes;
 * `onQuestion(q)` is given each question; `onFollow()` is told before it follows again.
 */
export function startFollowing(session, apply, onMode, onQuestion, onFollow) {
  $("present-live").hidden = true;
  $("present-bar-live").hidden = true;
  const show = (mode, detail) => {
    const [words, buttons] = FOLLOW_WORDS[mode];
    const why = mode === "ended" && detail ? ` (${detail}). The page stays as it was: explore it, or Save & share your own copy.` : "";
    liveBar(mode, words.replace("%", session.code) + why, buttons);
    if (mode === "ended" || mode === "following") $("announce").textContent = mode === "ended" ? `The live session has ended.` : "";
    onMode();
  };
  const follower = createFollower({ code: session.code.replace("-", ""), apply, onMode: show, onQuestion });
  $("live-explore").addEventListener("click", () => follower.explore());
  $("live-follow").addEventListener("click", () => {
    onFollow();
    follower.follow();
  });
  if (!session.ended) {
    show("connecting");
    follower.connect();
  } else {
    fetch(`/api/live/${session.code}`)
      .then((r) => r.json())
      .then((s) => s.state && apply(s.state))
      // The last state is not to be had: the page shows the default engine.
      .catch(() => {})
      .finally(() => show("ended", session.ended));
  }
  return follower;
}
