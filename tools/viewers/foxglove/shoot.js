// Open an MCAP file in Foxglove Studio (headless Chromium, SwiftShader WebGL) with the page
// served by serve.js, at a mission time, and save a screenshot per tab; then read Foxglove's
// Problems panel.
//   node shoot.js BASE_URL OUT.png TIME_S [TAB_TEXT ...]
// The first shot is OUT.png (the layout's first tab), then OUT-<tab>.png per TAB_TEXT.
// Prints the shots, "problems: none" or each problem, and the page errors; exit status 1 on a
// page error, 2 on a problem.
const puppeteer = require("puppeteer-core");
const [base, out, timeS, ...tabs] = process.argv.slice(2);
const sleep = (s) => new Promise((r) => setTimeout(r, s * 1000));
// Seconds to let Foxglove load the file and draw the 3D scene in software; a tab switch.
const LOAD_S = +(process.env.UAVSIM_FOXGLOVE_LOAD_S || 25), TAB_S = 8;
(async () => {
  const browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium", headless: true,
    args: ["--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
      "--window-size=1600,1000"],
    defaultViewport: { width: 1600, height: 1000 },
  });
  const page = await browser.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message.slice(0, 300)));
  // Mission time t s is the epoch + t (uavsim's MCAP log times are mission times).
  const t = new Date(Math.round(+timeS * 1000)).toISOString().replace("Z", "000000Z");
  const ds = `ds=remote-file&ds.url=${encodeURIComponent(base + "/file.mcap")}&time=${t}`;
  await page.goto(`${base}/?${ds}`, { waitUntil: "load", timeout: 180000 });
  await sleep(LOAD_S);
  const shot = async (f) => { await page.screenshot({ path: f }); console.log("screenshot:", f); };
  await shot(out);
  for (const tab of tabs) {
    await page.locator(`::-p-text(${tab})`).click();
    await sleep(TAB_S);
    await shot(out.replace(/\.png$/, `-${tab.replace(/\W+/g, "_")}.png`));
  }
  await page.locator("::-p-text(Problems)").click();
  await sleep(2);
  const text = await page.evaluate(() => document.body.innerText);
  const clean = /No problems found/.test(text);
  if (clean) console.log("problems: none");
  else {
    const problems = out.replace(/\.png$/, "-problems.png");
    await page.screenshot({ path: problems });
    const panel = text.split("Problems").slice(1).join("Problems").split("\n").filter((l) => l.trim()).slice(0, 20);
    console.log("problems: the Problems panel is not empty (" + problems + "):\n  " + panel.join("\n  "));
  }
  for (const e of errors) console.log("page error:", e);
  await browser.close();
  process.exit(errors.length ? 1 : clean ? 0 : 2);
})().catch((e) => { console.error(e); process.exit(1); });
