"""The paper's sections of ``beltsync report``: Tables 1-3, Figures 9-15, the modelling
choices (:mod:`.paper_report`), the sensitivity and ceiling tables
(:mod:`.paper_sensitivity`), the elbow's fold (:mod:`.paper_fold`); the study keys
``paper:`` and ``guidance:`` that ask for them (:mod:`.studies`), added through the
extension point ``beltsync.studies`` (:mod:`beltsync.report.extensions`).
"""
