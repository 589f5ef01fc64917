// Live sessions under a classroom's load: FOLLOWERS event streams on one instance, a teacher
// publishing RATE states a second for SECONDS, one follower that never reads. Prints the
// publish-to-receive time (from the teacher's PUT being sent to a follower reading the state:
// p50, p95, p99, max over every state every follower received), how many followers ended on the
// final state, and the server's memory per follower (VmRSS before and after they connect).
// With --pg URL two instances share PostgreSQL: the teacher publishes to A, the followers are on B.
// With --answers, a question instead: the teacher asks it on A, FOLLOWERS answer it once each at
// random moments over SECONDS (on A and B in turn with --pg), and the teacher's page polls the
// count every --poll ms as the page does; prints the answer-to-tally time (from an answer's PUT
// sent to the first count the teacher reads that includes it: p50, p95, max) and how long after
// the last answer the teacher's count was complete.
// Usage: node scripts/bench-live.mjs [--followers 1000] [--rate 20] [--seconds 10] [--pg URL]
//        [--stalled 1] [--answers] [--poll 100] [--bin target/release/stirling-lab]
import { spawn } from "node:child_process";
import { once } from "node:events";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import http from "node:http";
import net from "node:net";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { createInterface } from "node:readline";

const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const FOLLOWERS = Number(arg("followers", 1000));
const RATE = Number(arg("rate", 20));
const SECONDS = Number(arg("seconds", 10));
const PG = arg("pg", null);
const BIN = arg("bin", "target/release/stirling-lab");
const STALLED = Number(arg("stalled", 1)); // followers that never read (0 for the comparison)
const ANSWERS = process.argv.includes("--answers");
const POLL_MS = Number(arg("poll", 100)); // the page's TALLY_EVERY_MS

const dir = mkdtempSync(join(tmpdir(), "stirling-bench-live-"));
const children = [];

async function serve(db) {
  const child = spawn(BIN, ["serve", "--addr", "127.0.0.1:0", "--db", db], {
    stdio: ["ignore", "pipe", "inherit"],
    env: { ...process.env, RUST_LOG: "warn" },
  });
  children.push(child);
  const [line] = await once(createInterface({ input: child.stdout }), "line");
  return { url: line.trim().split(" ").pop(), pid: child.pid };
}

const rssKiB = (pid) => Number(/VmRSS:\s+(\d+)/.exec(readFileSync(`/proc/${pid}/status`, "utf8"))[1]);
const agent = new http.Agent({ keepAlive: true, maxSockets: 1 });

function request(base, method, path, body, token, via = agent) {
  return new Promise((ok, fail) => {
    const data = body === undefined ? undefined : JSON.stringify(body);
    const req = http.request(`${base}${path}`, {
      method,
      agent: via,
      headers: {
        ...(data ? { "content-type": "application/json", "content-length": Buffer.byteLength(data) } : {}),
        ...(token ? { authorization: `Bearer ${token}` } : {}),
      },
    }, (res) => {
      let text = "";
      res.on("data", (c) => (text += c));
      res.on("end", () => ok({ status: res.statusCode, body: text ? JSON.parse(text) : null }));
    });
    req.on("error", fail);
    req.end(data);
  });
}

/** A follower: its event stream, each state's number and arrival time. */
function follow(base, code, sentAt, latencies) {
  return new Promise((ok, fail) => {
    const f = { last: -1 };
    const req = http.get(`${base}/api/live/${code}/events`, { agent: false }, (res) => {
      if (res.statusCode !== 200) return fail(new Error(`follower got ${res.statusCode}`));
      let buf = "";
      res.setEncoding("utf8");
      res.on("data", (chunk) => {
        const now = performance.now();
        buf += chunk;
        let end;
        while ((end = buf.indexOf("\n\n")) >= 0) {
          const id = /^id: (\d+)$/m.exec(buf.slice(0, end));
          buf = buf.slice(end + 2);
          if (!id) continue;
          const seq = Number(id[1]);
          if (f.last < 0) ok(f);
          f.last = seq;
          if (sentAt.has(seq)) latencies.push(now - sentAt.get(seq));
        }
      });
    });
    req.on("error", fail);
    f.close = () => req.destroy();
  });
}

const pct = (xs, p) => xs[Math.min(xs.length - 1, Math.floor((p / 100) * xs.length))];

/** The question benchmark (--answers): FOLLOWERS answers over SECONDS, the teacher polling. */
async function answers(a, b, code, token) {
  const many = new http.Agent({ keepAlive: true, maxSockets: 64 });
  const asked = await request(a.url, "POST", `/api/live/${code}/questions`, { prompt: "At what T_h?", kind: "number", unit: "K", answer: { computed: "onset_t_h_k" } }, token);
  if (asked.status !== 201) throw new Error(`ask: ${asked.status}`);
  const qid = asked.body.question_id;
  const ids = [];
  for (let i = 0; i < FOLLOWERS; i += 50) {
    ids.push(...(await Promise.all(Array.from({ length: Math.min(50, FOLLOWERS - i) }, async (_, k) => {
      const on = (i + k) % 2 && PG ? b : a;
      const r = await request(on.url, "POST", `/api/live/${code}/followers`, undefined, undefined, many);
      if (r.status !== 201) throw new Error(`follower: ${r.status}`);
      return { on, id: r.body.follower_id };
    }))));
  }
  const reads = []; // [time the count was read, the count]
  let polling = true;
  const teacher = (async () => {
    while (polling) {
      const next = performance.now() + POLL_MS;
      const r = await request(a.url, "GET", `/api/live/${code}/questions/${qid}`, undefined, token);
      reads.push([performance.now(), r.body.count]);
      const wait = next - performance.now();
      if (wait > 0) await new Promise((ok) => setTimeout(ok, wait));
    }
  })();
  const t0 = performance.now();
  const sent = await Promise.all(ids.map(async ({ on, id }) => {
    await new Promise((ok) => setTimeout(ok, Math.random() * SECONDS * 1000));
    const at = performance.now();
    const r = await request(on.url, "PUT", `/api/live/${code}/questions/${qid}/answers/${id}`, { value: 340 + Math.random() * 40 }, undefined, many);
    if (r.status !== 204) throw new Error(`answer: ${r.status} ${JSON.stringify(r.body)}`);
    return { at, acked: performance.now() };
  }));
  const lastAck = Math.max(...sent.map((s) => s.acked));
  while (!reads.length || reads.at(-1)[1] < FOLLOWERS) {
    if (performance.now() - lastAck > 10000) break;
    await new Promise((ok) => setTimeout(ok, POLL_MS));
  }
  polling = false;
  await teacher;
  // The k-th answer acknowledged is in the first count read after its acknowledgement that has k.
  sent.sort((x, y) => x.acked - y.acked);
  const toTally = sent.map((s, k) => {
    const seen = reads.find(([t, n]) => t >= s.acked && n >= k + 1);
    return seen ? seen[0] - s.at : Infinity;
  }).sort((x, y) => x - y);
  const complete = reads.find(([, n]) => n >= FOLLOWERS);
  const ms = (v) => `${v.toFixed(1)} ms`;
  console.log(`bench-live --answers: ${FOLLOWERS} followers answering over ${((Math.max(...sent.map((s) => s.at)) - t0) / 1000).toFixed(1)} s${PG ? ", on instances A and B in turn (PostgreSQL between), the teacher on A" : " on one instance"}, the teacher reading the count every ${POLL_MS} ms`);
  console.log(`  answer to tally: p50 ${ms(pct(toTally, 50))}, p95 ${ms(pct(toTally, 95))}, max ${ms(toTally.at(-1))}`);
  console.log(`  the count complete (${complete ? complete[1] : reads.at(-1)[1]} of ${FOLLOWERS}) ${complete ? ms(complete[0] - lastAck) : "never"} after the last answer was acknowledged`);
  process.exitCode = complete && pct(toTally, 95) <= 200 && complete[0] - lastAck <= 1000 ? 0 : 1;
}

/** The broadcast benchmark: FOLLOWERS streams, the teacher publishing RATE states a second. */
async function broadcast(a, b, code, token) {
  const sentAt = new Map();
  const latencies = [];
  const before = rssKiB(b.pid);
  const followers = [];
  for (let i = 0; i < FOLLOWERS; i += 100) {
    followers.push(...(await Promise.all(
      Array.from({ length: Math.min(100, FOLLOWERS - i) }, () => follow(b.url, code, sentAt, latencies)))));
  }
  // Followers that never read a byte after their request.
  const stalled = Array.from({ length: STALLED }, () => {
    const s = net.connect(Number(new URL(b.url).port), "127.0.0.1");
    s.write(`GET /api/live/${code}/events HTTP/1.1\r\nHost: x\r\n\r\n`);
    s.pause();
    return s;
  });
  await new Promise((r) => setTimeout(r, 3000));
  const after = rssKiB(b.pid);

  // The teacher: RATE states a second, each sent when its time comes (one in flight, as the page).
  const n = RATE * SECONDS;
  const puts = [];
  const t0 = performance.now();
  for (let i = 1; i <= n; i++) {
    const due = t0 + (i * 1000) / RATE;
    const wait = due - performance.now();
    if (wait > 0) await new Promise((r) => setTimeout(r, wait));
    sentAt.set(i, performance.now());
    const res = await request(a.url, "PUT", `/api/live/${code}`, { params: { t_h: 400 + (i % 800) } }, token);
    puts.push(performance.now() - sentAt.get(i));
    if (res.status !== 204) throw new Error(`publish ${i}: ${res.status}`);
  }
  await new Promise((r) => setTimeout(r, 2000));
  const finalOk = followers.filter((f) => f.last === n).length;
  const status = await request(a.url, "GET", `/api/live/${code}`);
  latencies.sort((x, y) => x - y);
  puts.sort((x, y) => x - y);
  const ms = (v) => `${v.toFixed(1)} ms`;
  console.log(`bench-live: ${FOLLOWERS} followers${PG ? " on instance B (teacher on A, PostgreSQL between)" : ""}, ${RATE} states/s for ${SECONDS} s, ${STALLED} stalled follower(s)`);
  console.log(`  publish to receive: p50 ${ms(pct(latencies, 50))}, p95 ${ms(pct(latencies, 95))}, p99 ${ms(pct(latencies, 99))}, max ${ms(latencies.at(-1))} over ${latencies.length} deliveries (${((100 * latencies.length) / (n * FOLLOWERS)).toFixed(1)} % of ${n} × ${FOLLOWERS})`);
  console.log(`  the teacher's PUT: p50 ${ms(pct(puts, 50))}, p95 ${ms(pct(puts, 95))}, max ${ms(puts.at(-1))}`);
  console.log(`  final state (#${n}) reached ${finalOk} of ${FOLLOWERS} followers; the presenter's count says ${status.body.followers}`);
  console.log(`  server memory: ${(before / 1024).toFixed(1)} MiB before, ${(after / 1024).toFixed(1)} MiB with the followers: ${((after - before) / FOLLOWERS).toFixed(1)} KiB per follower`);
  for (const f of followers) f.close();
  for (const s of stalled) s.destroy();
  process.exitCode = finalOk === FOLLOWERS ? 0 : 1;
}

try {
  const a = await serve(PG ?? join(dir, "a.db"));
  const b = PG ? await serve(PG) : a;
  const started = await request(a.url, "POST", "/api/live", {});
  if (started.status !== 201) throw new Error(`start: ${started.status}`);
  const { code, presenter_token: token } = started.body;
  await (ANSWERS ? answers : broadcast)(a, b, code, token);
} finally {
  for (const c of children) c.kill("SIGTERM");
  await Promise.all(children.map((c) => once(c, "exit")));
  rmSync(dir, { recursive: true, force: true });
}
