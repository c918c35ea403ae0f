//! Coefficients of the stiffly accurate, L-stable Rosenbrock methods, in the transformed form of
//! Hairer & Wanner (Solving ODEs II, §IV.7, Eq. 7.25 with u_i = Σ_j γ_ij k_j):
//!
//! ```text
//! (I/(hγ) − J) u_i = f(t + c_i h, y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (C_ij/h) u_j + h d_i ∂f/∂t
//! y_new = y + Σ b_j u_j,   error estimate = Σ ê_j u_j
//! ```
//!
//! Both methods are stiffly accurate: the last rows of `a` plus the last stage give b, and the
//! error estimate is the last stage alone (ê = e_s).

/// A Rosenbrock method with S stages.
#[derive(Debug)]
pub(crate) struct Tableau<const S: usize> {
    pub(crate) gamma: f64,
    /// Strictly lower triangular stage coefficients a_ij.
    pub(crate) a: [[f64; S]; S],
    /// Strictly lower triangular coupling coefficients C_ij.
    pub(crate) c_coupling: [[f64; S]; S],
    /// Stage times c_i.
    pub(crate) c: [f64; S],
    /// ∂f/∂t weights d_i.
    pub(crate) d: [f64; S],
    /// Solution weights.
    pub(crate) b: [f64; S],
    /// Error-estimate weights.
    pub(crate) b_err: [f64; S],
    /// The local error estimate is O(h^error_order); the step-size controller uses 1/error_order.
    pub(crate) error_order: u32,
    /// Continuous extension, where the method has one: K_r = Σ_j H_rj u_j (r = 1, 2, 3) and
    /// y(t + θh) = (1 − θ) y + θ (y_new + (1 − θ)(K_1 + θ (K_2 + θ K_3))).
    pub(crate) dense: Option<[[f64; S]; 3]>,
}

/// For a stiffly accurate method: b = (last row of a) + e_S, error estimate = e_S.
const fn stiffly_accurate_weights<const S: usize>(a: &[[f64; S]; S]) -> ([f64; S], [f64; S]) {
    let mut b = a[S - 1];
    b[S - 1] = 1.0;
    let mut e = [0.0; S];
    e[S - 1] = 1.0;
    (b, e)
}

const RODAS4_A: [[f64; 6]; 6] = [
    [0.0; 6],
    [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
    [
        3.314825187068521,
        2.896124015972201,
        0.9986419139977817,
        0.0,
        0.0,
        0.0,
    ],
    [
        1.221224509226641,
        6.019134481288629,
        12.53708332932087,
        -0.687886036105895,
        0.0,
        0.0,
    ],
    [
        1.221224509226641,
        6.019134481288629,
        12.53708332932087,
        -0.687886036105895,
        1.0,
        0.0,
    ],
];

/// Rodas4, order 4(3), 6 stages: Hairer & Wanner, Solving ODEs II (2nd ed. 1996), §VI.4, the
/// coefficients of their code RODAS.
pub(crate) const RODAS4: Tableau<6> = Tableau {
    gamma: 0.25,
    a: RODAS4_A,
    c_coupling: [
        [0.0; 6],
        [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
        [
            -0.1073529058151375,
            -9.594562251023355,
            -20.47028614809616,
            0.0,
            0.0,
            0.0,
        ],
        [
            7.496443313967647,
            -10.24680431464352,
            -33.99990352819905,
            11.7089089320616,
            0.0,
            0.0,
        ],
        [
            8.083246795921522,
            -7.981132988064893,
            -31.52159432874371,
            16.31930543123136,
            -6.058818238834054,
            0.0,
        ],
    ],
    c: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
    d: [0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0],
    b: stiffly_accurate_weights(&RODAS4_A).0,
    b_err: stiffly_accurate_weights(&RODAS4_A).1,
    error_order: 4,
    dense: None,
};

const RODAS5P_A: [[f64; 8]; 8] = {
    let row6 = [
        -7.502846399306121,
        2.561846144803919,
        -11.627539656261098,
        -0.18268767659942256,
        0.030198172008377946,
        0.0,
        0.0,
        0.0,
    ];
    let mut row7 = row6;
    row7[5] = 1.0;
    let mut row8 = row7;
    row8[6] = 1.0;
    [
        [0.0; 8],
        [3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [
            2.849394379747939,
            0.45842242204463923,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            -6.954028509809101,
            2.489845061869568,
            -10.358996098473584,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            2.8029986275628964,
            0.5072464736228206,
            -0.3988312541770524,
            -0.04721187230404641,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        row6,
        row7,
        row8,
    ]
};

/// Rodas5P, order 5(4), 8 stages: G. Steinebach, "Construction of Rosenbrock–Wanner method
/// Rodas5P and numerical benchmarks within the Julia differential equations package",
/// BIT Numer. Math. 63 (2023) 27.
pub(crate) const RODAS5P: Tableau<8> = Tableau {
    gamma: 0.21193756319429014,
    a: RODAS5P_A,
    c_coupling: [
        [0.0; 8],
        [-14.155112264123755, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [
            -17.97296035885952,
            -2.859693295451294,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            147.12150275711716,
            -1.41221402718213,
            71.68940251302358,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            165.43517024871676,
            -0.4592823456491126,
            42.90938336958603,
            -5.961986721573306,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            24.854864614690072,
            -3.0009227002832186,
            47.4931110020768,
            5.5814197821558125,
            -0.6610691825249471,
            0.0,
            0.0,
            0.0,
        ],
        [
            30.91273214028599,
            -3.1208243349937974,
            77.79954646070892,
            34.28646028294783,
            -19.097331116725623,
            -28.087943162872662,
            0.0,
            0.0,
        ],
        [
            37.80277123390563,
            -3.2571969029072276,
            112.26918849496327,
            66.9347231244047,
            -40.06618937091002,
            -54.66780262877968,
            -9.48861652309627,
            0.0,
        ],
    ],
    c: [
        0.0,
        0.6358126895828704,
        0.4095798393397535,
        0.9769306725060716,
        0.4288403609558664,
        1.0,
        1.0,
        1.0,
    ],
    d: [
        0.21193756319429014,
        -0.42387512638858027,
        -0.3384627126235924,
        1.8046452872882734,
        2.325825639765069,
        0.0,
        0.0,
        0.0,
    ],
    b: stiffly_accurate_weights(&RODAS5P_A).0,
    b_err: stiffly_accurate_weights(&RODAS5P_A).1,
    error_order: 5,
    // Steinebach's 4th-order continuous extension of Rodas5P (BIT 63 (2023) 27; the values as
    // tabulated by OrdinaryDiffEq.jl's RODAS5PH), pinned by the interpolation-order tests of
    // `solver.rs` against exact solutions.
    dense: Some([
        [
            25.948786856663858,
            -2.5579724845846235,
            10.433815404888879,
            -2.3679251022685204,
            0.524948541321073,
            1.1241088310450404,
            0.4272876194431874,
            -0.17202221070155493,
        ],
        [
            -9.91568850695171,
            -0.9689944594115154,
            3.0438037242978453,
            -24.495224566215796,
            20.176138334709044,
            15.98066361424651,
            -6.789040303419874,
            -6.710236069923372,
        ],
        [
            11.419903575922262,
            2.8879645146136994,
            72.92137995996029,
            80.12511834622643,
            -52.072871366152654,
            -59.78993625266729,
            -0.15582684282751913,
            4.883087185713722,
        ],
    ]),
};
