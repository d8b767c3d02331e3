// elbow-effort's page: what script adds to a page that works without it. The plots follow a
// form as it changes; the jobs panel submits a job, follows its progress and opens its result.
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const fmt = (x, digits = 1) => Number(x).toFixed(digits);

  // --- plots follow the form being filled in ---------------------------------------------
  // The curves plot at the form's dataset, load, method and forearm choice, of its muscles; the
  // surface of its muscle when it names one (a group keeps the surface shown).
  const curves = $("curves-plot");
  const surface = $("surface-plot");
  const PLOT_FIELDS = ["dataset", "load", "method", "include_forearm", "muscle"];
  const GROUPS = ["all", "flexors", "extensors"];
  function refreshPlots(form) {
    const params = new URLSearchParams();
    for (const name of PLOT_FIELDS) {
      const field = form.elements[name];
      if (field && field.value !== "") params.set(name, field.value);
    }
    const load = form.elements.load;
    if (!load || load.checkValidity()) {
      curves.src = "/plots/curves.svg?" + params.toString();
    }
    const muscle = params.get("muscle");
    if (muscle && !GROUPS.includes(muscle)) {
      const of = new URLSearchParams({ muscle });
      if (params.has("dataset")) of.set("dataset", params.get("dataset"));
      surface.src = "/plots/surface.svg?" + of.toString();
    }
  }
  if (curves && surface) {
    for (const form of document.querySelectorAll("form.ask")) {
      for (const name of PLOT_FIELDS) {
        const field = form.elements[name];
        if (field) field.addEventListener("change", () => refreshPlots(form));
      }
    }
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
      try {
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
        await follow(job.id);
      } catch (err) {
        jobStatus.textContent = "The request failed: " + err;
      }
    });
  }
  const jobProgress = $("job-progress");
  function showJob(job) {
    jobProgress.hidden = false;
    jobProgress.value = job.progress;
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
