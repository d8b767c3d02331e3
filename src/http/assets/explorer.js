// elbow-effort's API explorer: sends each operation's try-it form to this server and shows the
// status, the media type and the body. The list of operations is the page's own HTML.
"use strict";

(function () {
  for (const form of document.querySelectorAll("form.try")) {
    form.hidden = false;
    const out = form.parentElement.querySelector("pre.response");
    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      const method = form.dataset.method;
      const query = form.elements.query.value.trim();
      const url = form.elements.path.value + (query ? "?" + query.replace(/^\?/, "") : "");
      const init = { method, headers: {} };
      if (form.elements.body) {
        init.headers["content-type"] = "application/json";
        init.body = form.elements.body.value;
      }
      out.textContent = `${method} ${url} …`;
      try {
        const response = await fetch(url, init);
        const type = response.headers.get("content-type") || "";
        let text = await response.text();
        if (type.includes("json")) {
          try {
            text = JSON.stringify(JSON.parse(text), null, 2);
          } catch (_) {
            /* shown as sent */
          }
        }
        out.textContent = `${response.status} ${response.statusText} (${type})\n\n${text}`;
      } catch (err) {
        out.textContent = "The request failed: " + err;
      }
    });
  }
})();
