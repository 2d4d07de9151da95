"""The report page's style sheet: a sticky table of contents beside the text on wide
screens (above it on narrow ones), the findings beside the headline figure, tables that
scroll inside their box rather than widen the page, and a print style (no navigation,
the folded appendix printed open where the browser allows it)."""

STYLE = """
:root { --ink: #111; --quiet: #555; --rule: #bbb; --wash: #f3f3f3; }
* { box-sizing: border-box; }
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1500px; padding: 0.8rem 1.2rem; color: var(--ink); line-height: 1.4;
       font-size: 15px; }
main { min-width: 0; }
h1 { font-size: 1.45rem; margin: 0.2rem 0; }
.subtitle { color: var(--quiet); font-size: 0.82rem; margin: 0 0 0.4rem; }
h2 { font-size: 1.2rem; border-bottom: 2px solid #444; padding-bottom: 0.15em;
     margin: 1.6em 0 0.5em; }
h3 { font-size: 1rem; margin: 1.2em 0 0.3em; }
p, li, figcaption { overflow-wrap: anywhere; }
td, th { overflow-wrap: break-word; }
.part-name { font-size: 0.8rem; letter-spacing: 0.08em; text-transform: uppercase;
             color: var(--quiet); margin: 2.4em 0 -1em; }
nav.toc { font-size: 0.84rem; }
nav.toc .toc-title { font-weight: 600; margin: 0.3em 0; }
nav.toc p { margin: 0.7em 0 0.15em; color: var(--quiet); font-size: 0.75rem;
            text-transform: uppercase; letter-spacing: 0.06em; }
nav.toc ol { margin: 0; padding-left: 1.2em; }
nav.toc a { color: #0b4f8a; text-decoration: none; }
nav.toc a:hover { text-decoration: underline; }
@media (min-width: 1100px) {
  body { display: grid; grid-template-columns: 14.5rem minmax(0, 1fr); column-gap: 1.8rem; }
  nav.toc { position: sticky; top: 0; align-self: start; max-height: 100vh;
            overflow-y: auto; padding: 0.6rem 0; }
}
#findings h2 { margin-top: 0.5em; }
.lead { display: grid; grid-template-columns: minmax(0, 1.15fr) minmax(0, 1fr);
        gap: 1.4rem; align-items: start; }
.lead ul { padding-left: 1.1em; margin: 0.3em 0; }
.lead li { margin-bottom: 0.35em; }
.lead figure { margin: 0; }
.lead h3 { margin-top: 0.4em; }
@media (max-width: 900px) { .lead { grid-template-columns: minmax(0, 1fr); } }
a.to { white-space: nowrap; font-size: 0.85em; }
table { border-collapse: collapse; margin: 0.4em 0 0.3em; font-size: 0.82rem; }
th, td { border-bottom: 1px solid var(--rule); padding: 0.15em 0.5em; text-align: right; }
th { border-bottom: 2px solid #444; background: var(--wash); }
td.key, th.key { text-align: left; }
td[title] { text-decoration: underline dotted; cursor: help; }
.scroll { overflow-x: auto; max-width: 100%; }
figure { margin: 0.8em 0 1.6em; }
figure img, figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.86rem; color: #333; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.8rem; }
code { background: #f1f1f1; padding: 0 0.2em; overflow-wrap: anywhere; }
.files { font-size: 0.76rem; color: var(--quiet); margin: 0 0 1.2em; }
.files a { color: var(--quiet); }
details.appendix { border-top: 1px solid var(--rule); }
details.appendix > summary { cursor: pointer; list-style-position: outside; margin-left: 1em; }
details.appendix > summary h2 { display: inline-block; border: none; font-size: 1.05rem;
                                margin: 0.5em 0; }
@media print {
  body { display: block; max-width: none; padding: 0; font-size: 10pt; }
  nav.toc { display: none; }
  .lead { grid-template-columns: minmax(0, 1fr); }
  details::details-content { content-visibility: visible; display: block; }
  details > summary { list-style: none; }
  figure, table, pre { break-inside: avoid; }
  h2, h3 { break-after: avoid; }
  .scroll { overflow: visible; }
  a { color: inherit; text-decoration: none; }
}
"""
