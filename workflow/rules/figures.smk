# Stage 5: the SI figures from the aggregated tables, and per-run diagnostics.


rule figure_binned:
    # Figs. 2-4 from the bins; Fig. 4 also draws every frame's cluster fraction under them
    input:
        binned="results/aggregate/binned.csv",
        frames="results/aggregate/frames.csv",
    output:
        png=report("results/figures/{fig}.png", category="SI figures"),
        pdf="results/figures/{fig}.pdf",
    wildcard_constraints:
        fig="fig2|fig3|fig4",
    params:
        args=figure_args,
        frames=lambda w, input: f"--frames {input.frames}" if w.fig == "fig4" else "",
        stem=lambda w, output: output.png[: -len(".png")],
    log:
        "logs/figures/{fig}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "jamflow figures {wildcards.fig} --aggregate {input.binned} {params.args}"
        " {params.frames} --out {params.stem} > {log} 2>&1"


rule figure_fig6:
    # SI Fig. 6 from the bins and every frame under them, and its view against strain
    input:
        binned="results/aggregate/binned.csv",
        frames="results/aggregate/frames.csv",
    output:
        png=report("results/figures/fig6.png", category="SI figures"),
        pdf="results/figures/fig6.pdf",
        strain_png=report("results/figures/fig6_strain.png", category="SI figures"),
        strain_pdf="results/figures/fig6_strain.pdf",
    params:
        args=lambda w: figure_args(w, "fig6"),
        variant=pseudo_variant_args,
    log:
        "logs/figures/fig6.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "(jamflow figures fig6 --aggregate {input.binned} --frames {input.frames} {params.args}"
        " {params.variant} --out results/figures/fig6"
        " && jamflow figures fig6_strain --frames {input.frames} {params.variant}"
        " --out results/figures/fig6_strain) > {log} 2>&1"


rule figure_frames:
    # Fig. 5 and the relaxation figure (beyond the SI) both draw per-frame rows; the
    # relaxation figure rides along here so that `all` (which lists figure_files()) builds it.
    input:
        "results/aggregate/frames.csv",
    output:
        png=report("results/figures/fig5.png", category="SI figures"),
        pdf="results/figures/fig5.pdf",
        relax_png=report("results/figures/relaxation.png", category="campaign figures"),
        relax_pdf="results/figures/relaxation.pdf",
    params:
        args=lambda w: (f"--mu-a {config['figures']['fig5_mu_a']}"
                        f" --mu-c {config['figures']['fig5_mu_c']}"),
    log:
        "logs/figures/fig5.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "(jamflow figures fig5 --frames {input} {params.args} --out results/figures/fig5"
        " && jamflow figures relaxation --frames {input} --out results/figures/relaxation)"
        " > {log} 2>&1"


rule figure_fig1b:
    # SI Fig. 1b pooled over every force-balanced frame of the sample entry's runs (mu = 0.1
    # quasi-static by default), so that both populations of two-contact particles show.
    # (every run of the sample entry, with its first analysis variant's per-frame table)
    input:
        runs=lambda w: [r.run_file for r in CAMPAIGN.runs(sample_run().entry)],
        tables=lambda w: [
            f"{r.dir}/{CAMPAIGN.entry(r.entry).analyses[0].key}/frames.csv"
            for r in CAMPAIGN.runs(sample_run().entry)
        ],
    output:
        png=report("results/figures/fig1b.png", category="SI figures"),
        pdf="results/figures/fig1b.pdf",
    params:
        contacts=lambda w: CAMPAIGN.entry(sample_run().entry).analyses[0].contacts,
    log:
        "logs/figures/fig1b.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "jamflow figures fig1b --run {input.runs} --all-frames --tables {input.tables}"
        " --contacts {params.contacts} --out results/figures/fig1b > {log} 2>&1"


rule figure_frame:
    input:
        lambda w: sample_run().run_file,
    output:
        png=report("results/figures/{fig}.png", category="SI figures"),
        pdf="results/figures/{fig}.pdf",
    wildcard_constraints:
        fig="packing",
    params:
        frame=config["figures"]["sample_frame"],
        analysis=lambda w: CAMPAIGN.entry(sample_run().entry).analyses[0].cli_args(),
    log:
        "logs/figures/{fig}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "jamflow figures {wildcards.fig} --run {input} --frame {params.frame}"
        " {params.analysis} --out results/figures/{wildcards.fig} > {log} 2>&1"


rule diagnostics:
    input:
        "results/{entry}/{protocol}/rate~{rate}/seed~{seed}/{akey}/frames.csv",
    output:
        png=report(
            "results/{entry}/{protocol}/rate~{rate}/seed~{seed}/{akey}/diagnostics.png",
            category="run diagnostics",
        ),
        pdf="results/{entry}/{protocol}/rate~{rate}/seed~{seed}/{akey}/diagnostics.pdf",
    params:
        stem=lambda w, output: output.png[: -len(".png")],
    log:
        "logs/{entry}/{protocol}/rate~{rate}/seed~{seed}/{akey}/diagnostics.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    group:
        "analysis"
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "jamflow figures diagnostics --frames {input} --out {params.stem} > {log} 2>&1"
