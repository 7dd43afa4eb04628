# Stage 4: all per-frame tables of the campaign, binned by Z_mu, Z_NR, Z and strain, separately
# for every (set, protocol, rate, mu, N, epsilon); mean, standard error and counts per bin.


rule aggregate:
    input:
        CAMPAIGN.frame_tables(),
    output:
        binned="results/aggregate/binned.csv",
        frames="results/aggregate/frames.csv",
    params:
        bins=" ".join(
            f"--bin {var}={width!r}"
            for var, width in config["aggregate"]["bin_widths"].items()
        ),
    log:
        "logs/aggregate.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../../envs/jamflow.yaml"
    shell:
        "jamflow aggregate {input} {params.bins} --out {output.binned}"
        " --frames-out {output.frames} > {log} 2>&1"
