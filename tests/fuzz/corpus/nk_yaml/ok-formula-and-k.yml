DATA:
  - type: formula 2
    wavelength_range: 1 12
    coefficients: 0 1.1 0.09 0.5 400
  - type: tabulated k
    data: |
        0.8 1e-4
        15.5 2e-3
PROPERTIES:
  - type: formula A
