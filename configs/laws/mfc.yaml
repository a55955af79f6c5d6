# The thesis's MFC (chapter 2) on the challenging case: the baseline of the laws study (thesis gains).
extends: ../base.yaml
name: laws_mfc
controller: {kind: mfc}
