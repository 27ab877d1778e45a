// The report overview: buttons that show the claims of one verdict (or all).
document.addEventListener("DOMContentLoaded", () => {
  for (const b of document.querySelectorAll("button.verdict-filter")) {
    b.addEventListener("click", () => {
      const v = b.dataset.verdict;
      for (const row of document.querySelectorAll("table.claims tr[data-verdict]")) {
        row.style.display = (v === "all" || row.dataset.verdict === v) ? "" : "none";
      }
    });
  }
});
