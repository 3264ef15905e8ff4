// One elicitation session in headless Chromium, as a person would do it: start from the case
// study, type a preference, confirm it, run the next round, check that the charts changed and
// that the preference shows in every cost breakdown, compare two plans, pick one and download
// it. Run by crates/cli/tests/browser.rs:
//   PREFSCHED_URL=http://127.0.0.1:PORT CHROMIUM=/usr/bin/chromium OUT=target/browser-screenshots node session.mjs
// Prints one line per step; exits non-zero (with the reason) on the first failed check.
import { chromium } from "playwright-core";
import { mkdirSync, mkdtempSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { tmpdir } from "node:os";

const base = process.env.PREFSCHED_URL;
const out = process.env.OUT || "screenshots";
const executablePath = process.env.CHROMIUM || "/usr/bin/chromium";
if (!base) throw new Error("set PREFSCHED_URL");
mkdirSync(out, { recursive: true });

function check(cond, what) {
  if (!cond) throw new Error(`check failed: ${what}`);
  console.log(`ok: ${what}`);
}

const browser = await chromium.launch({
  executablePath,
  headless: true,
  args: [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage",
  ],
});
let failed = false;
try {
  const context = await browser.newContext({
    acceptDownloads: true,
    viewport: { width: 1400, height: 1000 },
  });
  const page = await context.newPage();
  page.setDefaultTimeout(120_000);
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e)));

  await page.goto(base);
  await page.screenshot({ path: join(out, "01-start.png"), fullPage: true });

  // A broken upload: a clear message on the page, not an error page.
  const dir = mkdtempSync(join(tmpdir(), "prefsched-"));
  const broken = join(dir, "broken.json");
  writeFileSync(broken, '{"agents": [{"id": "h", "kind": "human"}], "tasks": [');
  await page.setInputFiles("#upload input[name=instance]", broken);
  await page.click("#upload button[type=submit]");
  await page.waitForSelector(".notice.error");
  const uploadError = await page.textContent(".notice.error");
  check(/malformed JSON/.test(uploadError), `broken upload explained: ${uploadError.trim()}`);
  await page.screenshot({ path: join(out, "02-broken-upload.png"), fullPage: true });

  // Start from the case study; round 0 runs, the page follows its progress.
  await page.click("#start-case-study");
  await page.waitForSelector(".plan .chart svg");
  const round0 = await page.$$eval(".plan .chart svg", (els) => els.map((e) => e.outerHTML));
  check(round0.length >= 2, `round 0 shows ${round0.length} Gantt charts`);
  const lanes = await page.$$eval(".plan:first-of-type .chart svg text", (els) => els.map((e) => e.textContent));
  check(["human", "robot1", "robot4"].every((a) => lanes.includes(a)), "one lane per agent");
  check(await page.locator("#scatter svg").count() === 1, "scatter of all plans vs shown");
  await page.screenshot({ path: join(out, "03-round-0.png"), fullPage: true });

  // An unintelligible sentence: the page says what it could not understand.
  await page.fill("#sentence", "make it nicer please");
  await page.click("#say button[type=submit]");
  await page.waitForSelector(".notice.error");
  const nlError = await page.textContent(".notice.error");
  check(/could not understand/.test(nlError), "unintelligible sentence explained");

  // The preference: echo, confirm with weight 3.
  await page.fill("#sentence", "Finish assembly red as soon as possible.");
  await page.click("#say button[type=submit]");
  await page.waitForSelector(".pending .echo");
  const echo = await page.textContent(".pending .echo");
  check(/I understood: .*assembly = red.*affects \d+ tasks/s.test(echo), `echo: ${echo.trim()}`);
  await page.screenshot({ path: join(out, "04-echo.png"), fullPage: true });
  await page.fill(".pending input[name=weight]", "3");
  await page.click(".pending button.confirm");
  await page.waitForSelector("#prefs li");
  const prefs = await page.textContent("#prefs");
  const shownWeight = await page.inputValue("#prefs li input[name=weight]");
  check(/assembly = red/.test(prefs) && shownWeight === "3", `preference active with weight 3 (${shownWeight})`);

  // The next round; wait for its charts.
  await page.click("#next-round");
  await page.waitForSelector("#progress", { state: "attached" }).catch(() => {});
  await page.screenshot({ path: join(out, "05-progress.png"), fullPage: true });
  await page.waitForSelector(".round-number[data-round='1']");
  await page.waitForSelector(".plan .chart svg");
  const round1 = await page.$$eval(".plan .chart svg", (els) => els.map((e) => e.outerHTML));
  check(round1.length >= 2, `round 1 shows ${round1.length} Gantt charts`);
  check(round1.join() !== round0.join(), "the Gantt charts changed");
  const breakdowns = await page.$$eval(".plan .breakdown", (els) => els.map((e) => e.textContent));
  check(breakdowns.length === round1.length && breakdowns.every((b) => /assembly = red/.test(b)),
    "the preference shows in every cost breakdown");
  // Satisfaction in the person's terms: a bar per preference on every card, the solver's
  // arithmetic behind "details".
  const bars = await page.$$eval(".plan .sat-row", (els) => els.map((e) => e.textContent));
  check(bars.length >= round1.length && bars.every((b) => /assembly = red/.test(b) && /-?\d+ %/.test(b)),
    `satisfaction bars on every card (${bars[0]})`);
  check(!(await page.locator(".plan .breakdown >> nth=0").isVisible()), "the arithmetic is hidden");
  await page.click(".plan details.arithmetic summary >> nth=0");
  check(await page.locator(".plan .breakdown >> nth=0").isVisible(), "details shows the arithmetic");
  const words = await page.$$eval(".plan .description", (els) => els.map((e) => e.textContent.trim()));
  check(words.length >= 2 && new Set(words).size >= Math.ceil(0.8 * words.length) && words.every((w) => /\d/.test(w)),
    `plans told apart in words (${new Set(words).size} distinct of ${words.length}: "${words[0]}")`);
  await page.screenshot({ path: join(out, "06-round-1.png"), fullPage: true });

  // What the preference costs the first plan: re-solved without it.
  await page.click(".plan form.why button >> nth=0");
  await page.waitForSelector("#why li");
  const why = await page.textContent("#why");
  check(/without/.test(why) && /makespan/.test(why), `what each preference costs: ${why.replace(/\s+/g, " ").slice(0, 160)}`);
  await page.screenshot({ path: join(out, "06b-why.png"), fullPage: true });
  await page.locator("#scatter").screenshot({ path: join(out, "07-scatter.png") });

  // Compare two plans side by side.
  await page.selectOption("#compare select[name=a]", { index: 0 });
  await page.selectOption("#compare select[name=b]", { index: 1 });
  await page.click("#compare button[type=submit]");
  await page.waitForSelector(".compare .plan");
  check(await page.locator(".compare .plan").count() === 2, "two plans side by side");
  await page.screenshot({ path: join(out, "08-compare.png"), fullPage: true });
  await page.goBack();

  // Pick the first plan and download it.
  await page.waitForSelector(".plan form.pick button");
  await page.click(".plan form.pick button >> nth=0");
  await page.waitForSelector("#chosen");
  const [json] = await Promise.all([page.waitForEvent("download"), page.click("#download-json")]);
  const jsonPath = join(out, "chosen.json");
  await json.saveAs(jsonPath);
  const chosen = JSON.parse(readFileSync(jsonPath, "utf8"));
  check(Array.isArray(chosen.tasks) && chosen.tasks.length === 44 && chosen.makespan > 0,
    `downloaded schedule: 44 tasks, makespan ${chosen.makespan}`);
  const [svg] = await Promise.all([page.waitForEvent("download"), page.click("#download-svg")]);
  const svgPath = join(out, "chosen.svg");
  await svg.saveAs(svgPath);
  check(readFileSync(svgPath, "utf8").startsWith("<svg"), "downloaded SVG chart");
  await page.screenshot({ path: join(out, "09-picked.png"), fullPage: true });

  // Two hard preferences that cannot both hold: the round reports the conflicting pair in the
  // person's words, beside the preferences, and the session stays usable.
  for (const sentence of ["The red assembly must be done by time 80", "The blue assembly must be done by time 120"]) {
    await page.fill("#sentence", sentence);
    await page.click("#say button[type=submit]");
    await page.waitForSelector(".pending .echo");
    await page.check(".pending input[name=hard]");
    await page.click(".pending button.confirm");
    await page.waitForSelector(`#prefs li:has-text("${sentence}")`);
  }
  await page.click("#next-round");
  await page.waitForSelector("#conflict", { timeout: 180_000 });
  const conflict = await page.textContent("#conflict");
  check(/red assembly must be done by time 80/.test(conflict) && /blue assembly must be done by time 120/.test(conflict),
    `conflict named with both sentences: ${conflict.trim().slice(0, 200)}`);
  check(await page.locator("#prefs li").count() >= 3, "the session keeps its preferences");
  await page.screenshot({ path: join(out, "10-conflict.png"), fullPage: true });
  check(pageErrors.length === 0, `no script errors (${pageErrors.join("; ")})`);
} catch (e) {
  failed = true;
  console.error(String(e && e.stack || e));
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
