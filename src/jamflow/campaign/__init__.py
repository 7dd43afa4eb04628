"""The campaign: a config fanned out into runs and analyses, what it will cost, and the
aggregation of its per-frame tables.

- :mod:`~jamflow.campaign.schema`: a config checked against
  ``workflow/schemas/config.schema.yaml``;
- :mod:`~jamflow.campaign.config`: the campaign of a config: which runs, which analyses, which
  files (what the Snakefile asks);
- :mod:`~jamflow.campaign.costs`: runs, frames, CPU hours and disk before it starts
  (``jamflow plan``);
- :mod:`~jamflow.campaign.resources`: what each workflow job asks its executor for;
- :mod:`~jamflow.campaign.aggregate`: the per-frame tables binned across seeds;
- :mod:`~jamflow.campaign.transition`: where, and how sharply, P_inf rises with Z_mu.
"""
