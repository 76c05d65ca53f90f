# A small tabulated n, k table (a few rows of Ordal's nickel, data/nk/Ni-Ordal.yml)
REFERENCES: |
    M. A. Ordal et al., Appl. Opt. 26, 744-752 (1987)
DATA:
  - type: tabulated nk
    data: |
        8.00 4.87 28.3
        10.0 5.88 32.6
        12.5 7.32 38.0
