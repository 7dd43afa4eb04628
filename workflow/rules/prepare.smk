# Stage 1-2a: resolve each entry's parameter set, and prepare one unjammed packing per seed.
# Every rate of a finite-rate entry starts from the same packing of a given seed.


rule parameters:
    output:
        "results/{entry}/parameters.json",
    params:
        parameters=lambda w: entry_of(w).parameters,
    log:
        "logs/{entry}/parameters.log",
    localrule: True
    run:
        # the resolved set, readable by `jamflow simulate --sets-file`; it changes (and so
        # reruns this entry's simulations) only when the entry's physics changes
        with open(output[0], "w") as fh:
            json.dump({wildcards.entry: params.parameters}, fh, indent=1, sort_keys=True)
        with open(log[0], "w") as fh:
            print(f"parameters of {wildcards.entry} -> {output[0]}", file=fh)


rule prepare:
    input:
        "results/{entry}/parameters.json",
    output:
        "results/{entry}/packings/seed~{seed}.h5",
    log:
        "logs/{entry}/prepare/seed~{seed}.log",
    benchmark:
        "benchmarks/{entry}/prepare/seed~{seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=lambda w, attempt: 10 * attempt,
    shell:
        "jamflow prepare --set {wildcards.entry} --sets-file {input} --seed {wildcards.seed}"
        " --out {output} > {log} 2>&1"
