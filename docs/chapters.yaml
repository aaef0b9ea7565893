# The book's chapters and the report's experiments that reproduce each (docs/gen_pages.py writes one page
# per chapter from results/report/: report.json's numbers and each experiment's section, figures included).
- title: "Chapter 1: Veloce, L1 adaptive control"
  page: ch1-veloce
  experiments: [veloce_l1, veloce_regular_box, veloce_identification]
- title: "Chapter 2: the Gough-Stewart platform, redundant sensors and extended CTC"
  page: ch2-gough-stewart
  experiments: [gough_stewart_id, extended_ctc, gough_stewart_identification]
- title: "Chapter 3: fully-isotropic 2R2T mechanisms"
  page: ch3-2r2t
  experiments: [2r2t, isotropic_2r2t]
- title: "Chapter 4: CENTAUROB, a biped on hexapod legs"
  page: ch4-centaurob
  experiments: [centaurob_stairs]
- title: "Chapter 5: the Wide-Open robot"
  page: ch5-wide-open
  experiments: [wide_open_smc, wide_open_workspace, wide_open_design]
- title: "Beyond the book: a serial arm on a parallel base"
  page: macro-mini
  experiments: [macro_mini]
