#!/usr/bin/env python3
"""Write an OpenFOAM (ESI v1912) case for the DARPA SUBOFF bare hull (AFF-1) at drift beta.

Usage:
    make_case.py STL BETA_DEG CASE_DIR [--end N] [--coarsen K]

--coarsen K lowers every refinement level by K (surface level 5 - K, boxes likewise; a box
at level 0 is dropped), keeping the prism layers: the mesh-sensitivity variant.

The dictionaries below were written for this case (no tutorial file is copied). Conventions:

* Mesh axes = the project's body axes: x forward, y starboard, z down, origin at Roddy's
  (1990) moment reference, 2.013 m aft of the nose on the axis. The STL written by
  `addmass geometry configs/suboff.ron --stl` is already in these axes (metres).
* Half model: the flow at drift (velocity in the x-y plane past an axisymmetric hull) is
  mirror-symmetric about z = 0, so only z >= 0 is meshed, with a symmetryPlane at z = 0.
  The forces on the half hull are doubled for X, Y and N (post.py); Z, K, M of the half hull
  cancel with the mirror half and are discarded.
* Drift as Roddy: the body's velocity is U (cos b, -sin b, 0), i.e. v' = v/U = -sin b, so the
  free stream seen by the body is -U (cos b, -sin b, 0) = U (-cos b, sin b, 0).
* One mesh serves every beta (0-12 deg): the wake refinement boxes are widened towards +y,
  where the wake drifts at beta > 0, so that Y(beta) is not polluted by re-meshing.
"""

import math
import os
import sys

# Fixed conditions of issue 9 (Roddy 1990 captive-model condition, fresh water at 20 C).
U_INF = 3.344  # m/s (6.5 kn)
NU = 1.004e-6  # m^2/s
RHO = 998.2  # kg/m^3
L_REF = 4.261  # m, Roddy's reference length (L_pp)
NUTILDA_RATIO = 3.0  # freestream nuTilda / nu

# Hull extent in the body axes (checked against the STL's bounds by run_case.sh).
X_NOSE = 2.013
X_TAIL = 2.013 - 4.356

# Background mesh: about 1 L upstream of the nose, 3 L downstream of the tail, 1.5 L
# radially (y both sides, z on one side: half model), cells of 0.4 m (level 0).
X_MIN, X_MAX = -15.2, 6.4
Y_MIN, Y_MAX = -6.4, 6.4
Z_MIN, Z_MAX = 0.0, 6.4
H0 = 0.4

# Surface refinement level 5 -> 0.4 / 32 = 12.5 mm on the hull (64 cells on the half
# circumference, 20 across the radius of 0.254 m).
SURF_LEVEL = 5

# Prism layers for a wall-function first cell: the flat-plate estimate
# Cf = 0.075 / (log10 Re - 2)^2 = 2.8e-3 (ITTC 1957) gives u_tau = U sqrt(Cf/2) = 0.126 m/s,
# so a first layer of 1.5 mm has its centre at y+ = 0.75e-3 * 0.126 / 1.004e-6 ~ 94
# (inside the 30-150 target). 7 layers at ratio 1.25: 22.6 mm in all, the last 5.7 mm,
# below the 12.5 mm surface cell.
N_LAYERS = 7
FIRST_LAYER = 0.0015
EXPANSION = 1.25

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""


def write(case, rel, cls, obj, body):
    path = os.path.join(case, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(HEADER.format(cls=cls, obj=obj))
        f.write(body)


def block_mesh():
    nx = round((X_MAX - X_MIN) / H0)
    ny = round((Y_MAX - Y_MIN) / H0)
    nz = round((Z_MAX - Z_MIN) / H0)
    pts = [
        (X_MIN, Y_MIN, Z_MIN), (X_MAX, Y_MIN, Z_MIN), (X_MAX, Y_MAX, Z_MIN), (X_MIN, Y_MAX, Z_MIN),
        (X_MIN, Y_MIN, Z_MAX), (X_MAX, Y_MIN, Z_MAX), (X_MAX, Y_MAX, Z_MAX), (X_MIN, Y_MAX, Z_MAX),
    ]
    vs = "\n".join("    (%g %g %g)" % p for p in pts)
    return f"""
scale 1;

vertices
(
{vs}
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)
);

boundary
(
    // Every outer face except the mirror plane: in- and outflow switch by flux sign at
    // drift, so one freestream patch.
    farfield
    {{
        type patch;
        faces
        (
            (0 4 7 3)
            (1 2 6 5)
            (0 1 5 4)
            (3 7 6 2)
            (4 5 6 7)
        );
    }}
    symmetry
    {{
        type symmetryPlane;
        faces
        (
            (0 3 2 1)
        );
    }}
);
"""


def snappy(shift=0):
    # Refinement boxes (half model, z >= 0). y extends further to +y: at beta = 12 deg the wake
    # moves tan(12 deg) = 0.21 m sideways per metre aft.
    boxes = [
        ("box1", (-9.0, -1.5, 0.0), (3.5, 3.0, 1.5), 1),
        ("box2", (-6.5, -0.9, 0.0), (2.8, 1.9, 0.9), 2),
        ("box3", (-4.5, -0.5, 0.0), (2.4, 1.0, 0.5), 3),
        ("wake4", (-3.4, -0.3, 0.0), (-2.1, 0.55, 0.3), 4),
    ]
    boxes = [(n, lo, hi, lev - shift) for n, lo, hi, lev in boxes if lev - shift > 0]
    surf = SURF_LEVEL - shift
    geo = "\n".join(
        f"""    {n}
    {{
        type searchableBox;
        min ({lo[0]} {lo[1]} {lo[2]});
        max ({hi[0]} {hi[1]} {hi[2]});
    }}"""
        for n, lo, hi, _ in boxes
    )
    regions = "\n".join(
        f"""        {n} {{ mode inside; levels ((1e15 {lev})); }}""" for n, _, _, lev in boxes
    )
    return f"""
castellatedMesh true;
snap            true;
addLayers       true;

geometry
{{
    hull.stl
    {{
        type triSurfaceMesh;
        name hull;
    }}
{geo}
}}

castellatedMeshControls
{{
    maxLocalCells       3000000;
    maxGlobalCells      6000000;
    minRefinementCells  10;
    maxLoadUnbalance    0.10;
    nCellsBetweenLevels 3;

    features ();

    refinementSurfaces
    {{
        hull
        {{
            level ({surf} {surf});
            patchInfo {{ type wall; }}
        }}
    }}

    resolveFeatureAngle 30;

    refinementRegions
    {{
{regions}
    }}

    // A point in the water: above the hull, off every face of the background mesh.
    locationInMesh (0.5137 1.1213 0.9071);
    allowFreeStandingZoneFaces true;
}}

snapControls
{{
    nSmoothPatch    3;
    tolerance       2.0;
    nSolveIter      50;
    nRelaxIter      5;
    nFeatureSnapIter 10;
    implicitFeatureSnap false;
    explicitFeatureSnap false;
    multiRegionFeatureSnap false;
}}

addLayersControls
{{
    relativeSizes       false;
    layers
    {{
        hull {{ nSurfaceLayers {N_LAYERS}; }}
    }}
    firstLayerThickness {FIRST_LAYER};
    expansionRatio      {EXPANSION};
    minThickness        0.0002;
    nGrow               0;
    // The hull meets the mirror plane at 90 deg: a feature angle above that lets the layers
    // run down to the plane.
    featureAngle        130;
    slipFeatureAngle    30;
    nRelaxIter          5;
    nSmoothSurfaceNormals 1;
    nSmoothNormals      3;
    nSmoothThickness    10;
    maxFaceThicknessRatio 0.5;
    maxThicknessToMedialRatio 0.3;
    minMedialAxisAngle  90;
    nBufferCellsNoExtrude 0;
    nLayerIter          50;
    nRelaxedIter        20;
}}

meshQualityControls
{{
    maxNonOrtho         65;
    maxBoundarySkewness 20;
    maxInternalSkewness 4;
    maxConcave          80;
    minVol              1e-13;
    minTetQuality       1e-15;
    minArea             -1;
    minTwist            0.02;
    minDeterminant      0.001;
    minFaceWeight       0.05;
    minVolRatio         0.01;
    minTriangleTwist    -1;
    nSmoothScale        4;
    errorReduction      0.75;
    relaxed
    {{
        maxNonOrtho     75;
    }}
}}

writeFlags ( scalarLevels layerSets layerFields );

mergeTolerance 1e-6;
"""


def control(end):
    a_half = 0.5 * RHO * U_INF**2
    return f"""
application     simpleFoam;
startFrom       latestTime;
startTime       0;
stopAt          endTime;
endTime         {end};
deltaT          1;
writeControl    timeStep;
writeInterval   100;
purgeWrite      1;
writeFormat     binary;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   6;
runTimeModifiable true;

// Reference: 0.5 rho U^2 = {a_half:.3f} Pa; coefficients are formed by post.py.
functions
{{
    forces
    {{
        type            forces;
        libs            ("libforces.so");
        writeControl    timeStep;
        writeInterval   1;
        patches         (hull);
        // simpleFoam is kinematic: p is p/rho, so rho is the constant rhoInf.
        rho             rhoInf;
        rhoInf          {RHO};
        // Roddy's moment reference, 2.013 m aft of the nose on the axis = the body origin.
        CofR            (0 0 0);
        log             false;
        // The load distribution along the hull (forceBin.dat: pressure and viscous parts
        // per slice), as hydrodb's sections.csv: 96 slices over the hull's x extent.
        binData
        {{
            nBin        96;
            direction   (1 0 0);
            cumulative  no;
        }}
    }}

    yPlus
    {{
        type            yPlus;
        libs            ("libfieldFunctionObjects.so");
        writeControl    writeTime;
    }}

    // y+ per hull face with its centre, at the final write: post.py picks the parallel
    // middle body out of it.
    hullSurface
    {{
        type            surfaces;
        libs            ("libsampling.so");
        writeControl    writeTime;
        surfaceFormat   raw;
        fields          (yPlus p);
        interpolationScheme cell;
        surfaces
        (
            hull
            {{
                type        patch;
                patches     (hull);
                interpolate false;
            }}
        );
    }}

    residuals
    {{
        type            solverInfo;
        libs            ("libutilityFunctionObjects.so");
        fields          (p U nuTilda);
        writeControl    timeStep;
        writeInterval   1;
    }}
}}
"""


def fv_schemes():
    return """
ddtSchemes      { default steadyState; }

gradSchemes
{
    default         Gauss linear;
    grad(U)         cellLimited Gauss linear 1;
    grad(nuTilda)   cellLimited Gauss linear 1;
}

divSchemes
{
    default         none;
    div(phi,U)      bounded Gauss linearUpwind grad(U);
    div(phi,nuTilda) bounded Gauss linearUpwind grad(nuTilda);
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}

// snappy meshes have non-orthogonal faces next to the layers: limited correction.
laplacianSchemes { default Gauss linear limited corrected 0.33; }
interpolationSchemes { default linear; }
snGradSchemes   { default limited corrected 0.33; }
wallDist        { method meshWave; }
"""


def fv_solution():
    return """
solvers
{
    p
    {
        solver          GAMG;
        smoother        GaussSeidel;
        tolerance       1e-7;
        relTol          0.05;
    }
    Phi
    {
        solver          GAMG;
        smoother        GaussSeidel;
        tolerance       1e-7;
        relTol          0.01;
    }
    "(U|nuTilda)"
    {
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-9;
        relTol          0.1;
    }
}

// SIMPLEC: the consistent formulation tolerates p unrelaxed.
SIMPLE
{
    consistent      yes;
    nNonOrthogonalCorrectors 0;
    residualControl
    {
        p           1e-5;
        U           1e-6;
        nuTilda     1e-6;
    }
}

potentialFlow
{
    nNonOrthogonalCorrectors 3;
}

relaxationFactors
{
    equations
    {
        U           0.8;
        nuTilda     0.8;
    }
}
"""


def fields(beta_deg):
    b = math.radians(beta_deg)
    ux, uy = -U_INF * math.cos(b), U_INF * math.sin(b)
    nut_inf = NUTILDA_RATIO * NU
    chi = NUTILDA_RATIO
    fv1 = chi**3 / (chi**3 + 7.1**3)  # Spalart & Allmaras 1994, eq. for nu_t = nuTilda fv1
    nut = nut_inf * fv1
    sym = "    symmetry { type symmetryPlane; }\n"
    u = f"""
dimensions      [0 1 -1 0 0 0 0];
// beta = {beta_deg} deg: free stream U (-cos b, sin b, 0) so that the body's v' = -sin b.
internalField   uniform ({ux:.9g} {uy:.9g} 0);
boundaryField
{{
    farfield {{ type freestreamVelocity; freestreamValue $internalField; }}
    hull     {{ type noSlip; }}
{sym}}}
"""
    p = """
dimensions      [0 2 -2 0 0 0 0];
internalField   uniform 0;
boundaryField
{
    farfield { type freestreamPressure; freestreamValue uniform 0; }
    hull     { type zeroGradient; }
""" + sym + "}\n"
    nut_tilda = f"""
dimensions      [0 2 -1 0 0 0 0];
// Free stream nuTilda / nu = {NUTILDA_RATIO:g}.
internalField   uniform {nut_inf:.6g};
boundaryField
{{
    farfield {{ type freestream; freestreamValue $internalField; }}
    // nuTilda vanishes at the wall; the wall shear comes from nut's wall function.
    hull     {{ type fixedValue; value uniform 0; }}
{sym}}}
"""
    nut_f = f"""
dimensions      [0 2 -1 0 0 0 0];
// nut = nuTilda fv1, fv1 = chi^3/(chi^3 + cv1^3), chi = {chi:g}, cv1 = 7.1.
internalField   uniform {nut:.6g};
boundaryField
{{
    farfield {{ type calculated; value $internalField; }}
    // Spalding's (1961) law of the wall: valid through the buffer layer, so a y+ that
    // falls below 30 in places is still treated consistently.
    hull     {{ type nutUSpaldingWallFunction; value uniform 0; }}
{sym}}}
"""
    return u, p, nut_tilda, nut_f


def decompose(n):
    return f"""
numberOfSubdomains {n};
// The Debian build's scotch is a stub; hierarchical splits by sorted cell centres, so the
// halves have equal cell counts.
method          hierarchical;
coeffs
{{
    n           ({n} 1 1);
    order       xyz;
}}
"""


def main():
    args = sys.argv[1:]
    end = 1500
    shift = 0
    if "--coarsen" in args:
        i = args.index("--coarsen")
        try:
            shift = int(args[i + 1])
        except (IndexError, ValueError):
            sys.exit("--coarsen: needs an integer K")
        if not (0 <= shift < SURF_LEVEL):
            sys.exit(f"--coarsen: K = {shift} outside 0..{SURF_LEVEL - 1}")
        del args[i : i + 2]
    if "--end" in args:
        i = args.index("--end")
        end = int(args[i + 1])
        del args[i : i + 2]
    if len(args) != 3:
        sys.exit(__doc__)
    stl, beta_s, case = args
    try:
        beta = float(beta_s)
    except ValueError:
        sys.exit(f"BETA_DEG: not a number: {beta_s!r}")
    if not (0.0 <= beta <= 12.0):
        sys.exit(f"BETA_DEG: {beta} outside the 0-12 deg the mesh's wake boxes were made for")
    if not os.path.isfile(stl):
        sys.exit(f"STL: no such file: {stl}")

    os.makedirs(os.path.join(case, "constant", "triSurface"), exist_ok=True)
    dst = os.path.join(case, "constant", "triSurface", "hull.stl")
    if not os.path.exists(dst):
        os.symlink(os.path.abspath(stl), dst)

    write(case, "system/blockMeshDict", "dictionary", "blockMeshDict", block_mesh())
    write(case, "system/snappyHexMeshDict", "dictionary", "snappyHexMeshDict", snappy(shift))
    write(case, "system/controlDict", "dictionary", "controlDict", control(end))
    write(case, "system/fvSchemes", "dictionary", "fvSchemes", fv_schemes())
    write(case, "system/fvSolution", "dictionary", "fvSolution", fv_solution())
    write(case, "system/decomposeParDict", "dictionary", "decomposeParDict", decompose(2))
    write(case, "constant/transportProperties", "dictionary", "transportProperties",
          f"\ntransportModel Newtonian;\nnu {NU};\n")
    write(case, "constant/turbulenceProperties", "dictionary", "turbulenceProperties",
          "\nsimulationType RAS;\nRAS\n{\n    RASModel SpalartAllmaras;\n"
          "    turbulence on;\n    printCoeffs on;\n}\n")
    u, p, nt, nut = fields(beta)
    write(case, "0.orig/U", "volVectorField", "U", u)
    write(case, "0.orig/p", "volScalarField", "p", p)
    write(case, "0.orig/nuTilda", "volScalarField", "nuTilda", nt)
    write(case, "0.orig/nut", "volScalarField", "nut", nut)
    with open(os.path.join(case, "beta_deg"), "w") as f:
        f.write(f"{beta}\n")


if __name__ == "__main__":
    main()
