// elbow-effort's page: what script adds to a page that works without it. The plots follow the
// form as it changes; the /limits and /capacity forms answer in place (or say the server has no
// such route); the jobs panel submits a job, follows it and opens its result.
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const fmt = (x, digits = 1) => Number(x).toFixed(digits);

  // --- plots follow the effort form -------------------------------------------------------
  const form = $("effort-form");
  const curves = $("curves-plot");
  const surface = $("surface-plot");
  const singleMuscles = new Set(
    Array.from(document.querySelectorAll("#muscle option"))
      .map((o) => o.value)
      .filter((v) => !["all", "flexors", "extensors"].includes(v))
  );
  function refreshPlots() {
    const data = new FormData(form);
    const params = new URLSearchParams();
    for (const name of ["dataset", "load", "method", "include_forearm", "muscle"]) {
      params.set(name, data.get(name));
    }
    if (form.load.checkValidity()) {
      curves.src = "/plots/curves.svg?" + params.toString();
    }
    const muscle = data.get("muscle");
    if (singleMuscles.has(muscle)) {
      surface.src =
        "/plots/surface.svg?" + new URLSearchParams({ muscle, dataset: data.get("dataset") });
    }
  }
  if (form && curves && surface) {
    for (const name of ["dataset", "load", "method", "include_forearm", "muscle"]) {
      form.elements[name].addEventListener("change", refreshPlots);
    }
  }

  // --- /limits and /capacity --------------------------------------------------------------
  // A 404 without a parameter is the server's "no route": this server has no such operation.
  async function ask(url) {
    const response = await fetch(url, { headers: { accept: "application/json" } });
    const body = await response.json().catch(() => ({}));
    return { response, body };
  }
  function notAvailable(response, body) {
    return response.status === 404 && !body.parameter;
  }
  function intervals(list) {
    if (!list || list.length === 0) return "nowhere";
    return list.map(([lo, hi]) => `${fmt(lo)}–${fmt(hi)}°`).join(", ");
  }
  function limitsInWords(a) {
    return (
      `Within the limit of ${fmt(a.limit_n)} N over ${intervals(a.within_deg)}; ` +
      `exceeded over ${intervals(a.exceeded_deg)} ` +
      `(angles ${fmt(a.angle_range_deg[0])}–${fmt(a.angle_range_deg[1])}°).`
    );
  }
  function capacityInWords(a) {
    if (a.feasible === false) {
      return a.reason || a.detail || a.message || "Even no load at all exceeds the limit.";
    }
    const limiting = a.limiting_muscle ? `, limited by ${a.limiting_muscle.replace(/_/g, " ")}` : "";
    return (
      `At ${fmt(a.angle_deg)}°, at most ${fmt(a.max_load_n)} N at the wrist ` +
      `(${fmt(a.max_mass_kg, 2)} kg) for a limit of ${fmt(a.limit_n)} N${limiting}.`
    );
  }
  for (const id of ["limits-form", "capacity-form"]) {
    const f = $(id);
    if (!f) continue;
    f.addEventListener("submit", async (event) => {
      event.preventDefault();
      const out = f.querySelector("output");
      const params = new URLSearchParams(new FormData(f));
      out.textContent = "Asking…";
      try {
        const { response, body } = await ask(f.getAttribute("action") + "?" + params);
        if (notAvailable(response, body)) {
          out.textContent = "Not available on this server.";
        } else if (!response.ok) {
          out.textContent = `${body.title || response.status}: ${body.detail || ""}`;
        } else {
          const words = f.dataset.kind === "limits" ? limitsInWords : capacityInWords;
          const answers = body.by_muscle ? [body, ...body.by_muscle] : [body];
          out.textContent = answers.map(words).join(" ");
        }
      } catch (err) {
        out.textContent = "The request failed: " + err;
      }
    });
  }

  // --- jobs panel -------------------------------------------------------------------------
  const jobForm = $("job-form");
  const jobStatus = $("job-status");
  const jobResult = $("job-result");
  if (jobForm) {
    jobForm.hidden = false;
    jobForm.addEventListener("submit", async (event) => {
      event.preventDefault();
      const data = new FormData(jobForm);
      const kind = data.get("kind");
      const body = { load: Number(data.get("load")), direction: data.get("direction") };
      if (kind === "solve") body.angle = Number(data.get("angle"));
      if (data.get("h")) body.h = Number(data.get("h"));
      const model = {};
      for (const name of ["forearm_scale", "forearm_mass_kg"]) {
        if (data.get(name)) model[name] = Number(data.get(name));
      }
      if (Object.keys(model).length) body.model = model;
      jobResult.textContent = "";
      jobStatus.textContent = "Submitting…";
      const response = await fetch("/" + kind, {
        method: "POST",
        headers: { "content-type": "application/json" },
        body: JSON.stringify(body),
      });
      const job = await response.json().catch(() => ({}));
      if (!response.ok) {
        jobStatus.textContent = `${job.title || response.status}: ${job.detail || ""}`;
        return;
      }
      follow(job.id);
    });
  }
  function showJob(job) {
    const stage = job.stage ? `, ${job.stage}` : "";
    jobStatus.textContent =
      `Job ${job.id} (${job.kind}): ${job.state}, ${Math.round(100 * job.progress)}%${stage}` +
      (job.error ? ` — ${job.error}` : "");
  }
  async function follow(id) {
    for (;;) {
      const job = await (await fetch(`/jobs/${id}`)).json();
      showJob(job);
      if (["succeeded", "failed", "cancelled"].includes(job.state)) {
        if (job.state === "succeeded") openResult(job);
        return;
      }
      await new Promise((resolve) => setTimeout(resolve, 1000));
    }
  }
  async function openResult(job) {
    const result = await (await fetch(`/jobs/${job.id}/result`)).json();
    jobResult.replaceChildren();
    if (result.dataset) {
      const p = document.createElement("p");
      const a = document.createElement("a");
      a.href = "/?" + new URLSearchParams({ dataset: result.dataset });
      a.textContent = `Use the new dataset ${result.dataset}`;
      p.append("The sweep is a dataset now. ", a, ".");
      jobResult.append(p);
      return;
    }
    const table = document.createElement("table");
    table.innerHTML =
      "<caption>Muscle forces</caption><thead><tr><th scope=\"col\">Muscle</th>" +
      "<th scope=\"col\">Angle (deg)</th><th scope=\"col\">Load case</th>" +
      "<th scope=\"col\">Force (N)</th></tr></thead>";
    const tbody = document.createElement("tbody");
    for (const row of result.rows || []) {
      const tr = document.createElement("tr");
      for (const cell of [row.muscle, fmt(row.angle_deg), row.load_case, fmt(row.force_n)]) {
        const td = document.createElement("td");
        td.textContent = cell;
        tr.append(td);
      }
      tbody.append(tr);
    }
    table.append(tbody);
    jobResult.append(table);
    if (result.vtu) {
      const a = document.createElement("a");
      a.href = `/jobs/${job.id}/result.vtu`;
      a.download = `${job.id}.vtu`;
      a.textContent = "Download the stress field (.vtu, for ParaView)";
      const p = document.createElement("p");
      p.append(a);
      jobResult.append(p);
    }
  }
})();
