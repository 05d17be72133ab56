"""Tests of animtools.kinematics (Denavit-Hartenberg chains, Appendix B.4).

Oracles: the planar arm's closed form (sum of link vectors at cumulative
angles); central finite differences of forward kinematics for the Jacobian
(positions, and angular velocity from dR R^T); the same mechanism written in
both DH conventions by hand; and reference poses from Peter Corke's Robotics
Toolbox for Python (embedded below, see RTB_*).
"""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools import kinematics as K
from animtools.errors import InvalidInputError
from animtools.kinematics import DHChain, Joint, PRESETS

SETTINGS = settings(deadline=None, max_examples=60)

# Reference poses produced ONCE (not at test time) with
# roboticstoolbox-python 1.5.0 (spatialmath-python 1.1.19, numpy 2.4.6) in a
# throwaway venv, from rtb.models.DH.Puma560(), rtb.models.DH.UR5(),
# rtb.models.DH.Panda() and rtb.models.DH.Stanford():
#     poses = [robot.fkine(q).A for q in qs];  jacobian = robot.jacob0(qs[1])
# qs: zeros plus four draws of numpy default_rng(20261213).uniform(-2, 2, n)
# (Stanford's prismatic joint 3 drawn from uniform(0.3, 1.2)).  For UR5,
# robot.links[0].d was set to 0.089159 first (Universal Robots' published
# d1; rtb 1.5.0 ships 0.089459).  rtb's Panda includes the hand as its tool,
# Tz(0.103) Rz(-pi/4), and the flange d = 0.107 in joint 7.
RTB_PUMA560 = dict(
    q=[[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.163598029929977, -1.9711176126170682, -0.7282706484311685, 1.4243528830910788, -0.323615234969441, -1.7864775432482802], [-1.120551601880884, -0.8176094505672258, 1.4702804648037824, -1.1712670441452766, -0.29861686911630914, 1.9419259812091552], [0.8032738736533127, -1.1562938242611516, -0.3630473583972118, -1.071125268522386, 1.2025217190159996, -0.3128129252516878], [0.6372204865967284, -1.1236003394743812, 0.6410055882204277, 1.0898502250692612, 0.9414153435872583, -1.786179775272037]],
    poses=[[[1.0, 0.0, 0.0, 0.4521], [0.0, 1.0, 0.0, -0.15005], [0.0, 0.0, 1.0, 1.1036299999999999], [0.0, 0.0, 0.0, 1.0]], [[-0.008572089275508057, -0.9894240546182695, -0.14479834055746676, 0.13705049726709875], [-0.8866390817801897, -0.059436630447413756, 0.4586266734731415, -0.06111927758268795], [-0.4623825882809977, 0.1323152565043086, -0.8767525391755442, -0.12478251515692179], [0.0, 0.0, 0.0, 1.0]], [[0.8358830863818291, 0.30398350441425237, -0.4570486789662758, -0.11367282137481383], [-0.16259133599624, 0.9324027816241738, 0.3227833798051891, -0.10962152595815297], [0.5242742825656677, -0.19549701241587622, 0.8288047989585492, 0.712204523500483], [0.0, 0.0, 0.0, 1.0]], [[0.9342317828781301, -0.027283627270415115, -0.3556213991639416, 0.5288801438894818], [0.32288837106927537, 0.48823586787147083, 0.8107828545005262, 0.3320345923785293], [0.1515060252550382, -0.8722851259804679, 0.46493503127282093, 0.27853160443655284], [0.0, 0.0, 0.0, 1.0]], [[0.8459684026745353, 0.3743731897909656, 0.3797132818878385, 0.41487296943424634], [-0.07482797217815002, 0.7883968731585754, -0.6105990050544523, 0.12041561187541802], [-0.5279566613425778, 0.4881342900877982, 0.694972430089482, 0.6555567545307587], [0.0, 0.0, 0.0, 1.0]]],
    jacobian=[[0.06111927758268799, 0.31548903966453523, 0.15800042604731493, 0.0, 0.0, 0.0], [0.13705049726709875, 0.7314767017179606, 0.36633168188034, 0.0, 0.0, 0.0], [-3.8089120519432875e-18, -0.0018445577759164927, 0.16643405366567354, 0.0, 0.0, 0.0], [-1.9039777164144085e-17, 0.9182340068733034, 0.9182340068733034, 0.16947778666558586, -0.2201230033786995, -0.14479834055746676], [-8.529319869346608e-17, -0.3960382666124548, -0.3960382666124548, 0.39294250138268255, -0.878816598031285, 0.4586266734731415], [0.9999999999999999, 1.2141535894022514e-16, 1.2141535894022514e-16, -0.9038105279504408, -0.42335239506616673, -0.8767525391755442]],
)

RTB_UR5 = dict(
    q=[[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.0864818723097627, -1.2273942849623412, -1.078283715234718, 1.7561968556620706, 1.4316886892429883, 0.2598443275911446], [0.16011297797051816, 1.3171885206380956, -0.16857004383575358, 1.9039526729646283, -0.3596259129316479, -0.29315818156038764], [1.460265239978261, -0.05253246348945062, 0.849136331736156, -0.8980594818062166, -1.510768220251523, 1.6411149956466655], [0.90495159738603, -1.3484016849039677, -0.6546751747045709, -1.7200008811879837, 1.8529534701052408, 0.018540086179154702]],
    poses=[[[1.0, 0.0, 0.0, -0.81725], [0.0, 6.123233995736766e-17, -1.0, -0.19145], [0.0, 1.0, 6.123233995736766e-17, -0.005490999999999991], [0.0, 0.0, 0.0, 1.0]], [[0.9627060677165364, -0.004335610253811143, -0.27051474944167186, 0.10714873752627022], [-0.22574004831266195, 0.5382522663154632, -0.8119888720875827, -0.05527393943944495], [0.14912564423854302, 0.842772626685273, 0.5172000018759134, 0.7422079282427181], [0.0, 0.0, 0.0, 1.0]], [[-0.9094799844255675, -0.3662096812336991, -0.19681622722728434, -0.254424742014835], [0.19439794731970922, 0.04387447891713039, -0.9799410534198646, -0.22968586756394005], [0.3674991102127365, -0.9294974445744664, 0.03128744991820449, -0.583206542596302], [0.0, 0.0, 0.0, 1.0]], [[0.08038802092260722, 0.9823035194927952, 0.16916725949253364, 0.044283460678787884], [0.08851076831957376, -0.1760808327441542, 0.9803883843822324, -0.6352693041105348], [0.9928260723730139, -0.06383835784379913, -0.10109922890003588, -0.2714619269844495], [0.0, 0.0, 0.0, 1.0]], [[0.8925786354626819, -0.35590302159551246, 0.2768328353623561, 0.1843375405611982], [-0.4182653440072062, -0.42425850744971033, 0.8031555396428997, 0.0950697027847058], [-0.16839679782617772, -0.8326690567540794, -0.5275459794237477, 0.8955371472973621], [0.0, 0.0, 0.0, 1.0]]],
    jacobian=[[0.05527393943944495, -0.30406073362124425, -0.11773331540046672, 0.017763426220659146, -0.07666261139877853, 0.0], [0.10714873752627024, -0.5779446106234348, -0.22378205273715984, 0.03376390081076773, 0.029336260087866065, 0.0], [-3.702471158424422e-17, 0.0009715173005211979, 0.14406580723072912, -0.1189375716851066, 0.005959686030065064, 0.0], [-4.096661477957526e-17, 0.8849943482467987, 0.8849943482467987, 0.8849943482467987, -0.2431581106928951, -0.27051474944167186], [-8.935572593633475e-17, -0.4656017650001168, -0.4656017650001168, -0.4656017650001168, -0.46218371550530474, -0.8119888720875827], [0.9999999999999999, 6.699619665655209e-17, 6.699619665655209e-17, 6.699619665655209e-17, -0.8527956064180755, 0.5172000018759134]],
)

RTB_PANDA = dict(
    q=[[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [-1.0939897841949842, -1.7052366505583612, 0.7219663425954148, -0.10917257105085554, -1.9633570701520746, -0.4935579028168591, 0.6011417265415382], [1.081208384325766, -0.17785261920580986, -1.4977518112322654, 0.9842260638096372, -1.1745694807147156, 1.4941353870718581, -0.980725164423081], [-1.6004672531441266, -0.2230121435995538, -0.8934241288560707, 1.1371483437961367, -1.5892010418369757, 1.1909370374871777, -0.36414622563295396], [1.8888004038114938, 1.4265208842907837, -1.3534190149203504, -1.3338564442490766, 0.09439811535032927, 0.8489398662860648, -0.7556175991824441]],
    poses=[[[0.7071067811865476, 0.7071067811865475, 0.0, 0.088], [0.7071067811865475, -0.7071067811865476, -1.2246467991473532e-16, -2.571758278209442e-17], [-8.659560562354932e-17, 8.659560562354934e-17, -1.0, 0.823], [0.0, 0.0, 0.0, 1.0]], [[-0.5274595031033542, -0.3749883460550229, 0.7623452058673166, -0.19009466471196407], [-0.7064069230526295, -0.30493673508913083, -0.6387510052097748, 0.43867123460671686], [0.4719912410726275, -0.8754412189953701, -0.10405258494925126, 0.274625462151514], [0.0, 0.0, 0.0, 1.0]], [[0.7046418026916097, -0.6964997298539392, -0.1355288021525629, -0.39750652760299854], [-0.014152681781348682, 0.17716937839730632, -0.9840786111671711, -0.14813607751169272], [0.7094220404652751, 0.6953410225721636, 0.11498361113821168, 0.8539865502567878], [0.0, 0.0, 0.0, 1.0]], [[-0.1252044420304281, 0.5520567195716989, -0.8243526102776555, 0.10895467965444118], [0.32668339026689497, 0.8074956211716893, 0.4911504701334156, 0.4454400285834337], [0.9368040404586099, -0.20780808493483205, -0.28144979946011844, 0.6417650366067875], [0.0, 0.0, 0.0, 1.0]], [[-0.2682046351680102, 0.9476284299350457, -0.17339732539239042, 0.29629526961854563], [0.14024879019962114, -0.1396660097169985, -0.9802161407451286, 0.3854786065855834], [-0.9530983949844514, -0.287217277524475, -0.09544466967563724, 0.26197615679685593], [0.0, 0.0, 0.0, 1.0]]],
    jacobian=[[-0.43867123460671703, -0.026790658212163893, 0.00740186309870269, -0.06330000180223153, -0.005982032408393017, -0.19040568283896858, 0.0], [-0.19009466471196412, 0.051863737828885245, -0.0010694401912744122, -0.11434200321663289, -0.003746444891941213, -0.10135681103459018, 0.0], [5.667820594527162e-17, 0.4769869213738443, -0.03214050855367583, -0.11477689466262397, -0.020829163333596197, 0.072914146772245, 0.0], [3.9468341635166563e-17, 0.8884650695393962, -0.4548029631895057, -0.7074527283670428, -0.3931518495246452, -0.2720020130245069, 0.7623452058673166], [6.838123831395628e-17, 0.45894424520670923, 0.8804480076548095, -0.26574178486673683, 0.9179904284547674, -0.17035022258716614, -0.6387510052097748], [0.9999999999999999, -6.334688283173363e-17, -0.1340357060291095, 0.6548984202926957, -0.0522034144552206, -0.9470985727869717, -0.10405258494925126]],
)

RTB_STANFORD = dict(
    q=[[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.6113126707499732, -0.8492128940257171, 0.3807999318847518, -1.8431619593643154, 1.2284327693556536, -1.331059504841353], [-0.3798187081629125, -1.8764563563676129, 0.3333529461423279, 1.571712306333624, 0.5308690087204488, 0.8641322360447878], [0.590858894214215, -1.5512414818897104, 1.1724274706490116, 0.8169013095508175, 1.895229351868486, -1.5887539720102382], [-1.903903566004535, -0.3337553151659116, 0.6003073523864039, 0.7745368965532604, -1.0015346445905617, 1.3759841290922803]],
    poses=[[[6.123233995736766e-17, 1.0, 0.0, 1.2430165011345635e-18], [-1.0, 6.123233995736766e-17, 1.5040389444259048e-49, 0.13369999999999999], [0.0, 0.0, 1.0, 0.412], [0.0, 0.0, 0.0, 1.0]], [[-0.3119491864729167, 0.43900006353857085, -0.8425951870691029, -0.31084983988360976], [0.9500542232621163, 0.13554215922998747, -0.2811143822949828, -0.054598011949600816], [-0.009202060676962158, -0.8882045188380903, -0.45935613068173375, 0.6635466403252428], [0.0, 0.0, 0.0, 1.0]], [[0.41701542969586897, 0.08294207841087321, -0.9051070340155656, -0.24567574428709582], [0.6529713857252214, 0.6653678748329915, 0.3618203429387472, 0.2420341193478978], [0.6322392749740037, -0.7418936600140974, 0.22330986635442926, 0.31168653907755534], [0.0, 0.0, 0.0, 1.0]], [[0.38306311040016316, 0.6686505560138345, 0.6373139629671882, -1.0479517770493967], [-0.6254757053889536, 0.6954628980462338, -0.35371103942247084, -0.5419717457642876], [-0.6797372988285573, -0.26313074959708516, 0.684630859074971, 0.43492517621876164], [0.0, 0.0, 0.0, 1.0]], [[0.3562451870295756, 0.4681334229007016, 0.8086658550239002, 0.1906536564095442], [-0.840765479384318, -0.21700183771868714, 0.4960076724228874, 0.1421293308542607], [0.40767974611687596, -0.8565986812912948, 0.3162845614570748, 0.9791816674909068], [0.0, 0.0, 0.0, 1.0]]],
    jacobian=[[0.05459801194960078, 0.2059903679159881, -0.6147944243802278, 0.0, 0.0, 0.0], [-0.31084983988360976, 0.14437340677823218, -0.4308937666067763, 0.0, 0.0, 0.0], [-1.5446423006662926e-20, 0.2858896218202307, 0.6605742786775832, 0.0, 0.0, 0.0], [3.212948462192846e-17, -0.5739428942146135, 0.0, -0.6147944243802278, 0.4072668362893075, -0.8425951870691029], [-3.726664656596998e-17, 0.818895325533461, 0.0, -0.4308937666067763, -0.8906990700347823, -0.2811143822949828], [1.0, 7.693093421642708e-17, 0.0, 0.6605742786775832, -0.2019625972750218, -0.45935613068173375]],
)


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x=0.0, y=0.0, z=0.0):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def hand():
    # rtb.models.DH.Panda's tool: transl(0, 0, 0.103) @ trotz(-pi/4).
    return trans(z=0.103) @ rot_z(-math.pi / 4)


def random_q(chain, rng, shape=()):
    q = rng.uniform(-2.0, 2.0, shape + (chain.n,))
    for i, j in enumerate(chain.joints):
        if j.type == "prismatic":
            q[..., i] = rng.uniform(0.3, 1.2, shape)
    return q


def rigid(rng):
    a, b, c = rng.uniform(-3, 3, 3)
    return trans(*rng.uniform(-1, 1, 3)) @ rot_z(a) @ rot_x(b) @ rot_z(c)


angles = st.floats(-4.0, 4.0, allow_nan=False)
lengths = st.floats(0.1, 3.0)


# --- Eq. B.63 and the standard link transform -------------------------------------

@given(a=lengths, alpha=angles, d=angles, theta=angles)
@SETTINGS
def test_link_transform_is_the_product_of_its_screws(a, alpha, d, theta):
    np.testing.assert_allclose(K.link_transform(a, alpha, d, theta),
                               trans(x=a) @ rot_x(alpha) @ trans(z=d) @ rot_z(theta), atol=1e-14)
    np.testing.assert_allclose(K.link_transform(a, alpha, d, theta, "standard"),
                               rot_z(theta) @ trans(z=d) @ trans(x=a) @ rot_x(alpha), atol=1e-14)


def test_link_transform_broadcasts_and_checks():
    out = K.link_transform([0.0, 1.0], 0.5, np.zeros((3, 1)), 0.25)
    assert out.shape == (3, 2, 4, 4)
    np.testing.assert_array_equal(out[..., 3, :], np.broadcast_to([0, 0, 0, 1.0], (3, 2, 4)))
    with pytest.raises(InvalidInputError, match="convention"):
        K.link_transform(0, 0, 0, 0, "craig")
    with pytest.raises(InvalidInputError, match="theta contains NaN"):
        K.link_transform(0, 0, 0, np.nan)


# --- forward kinematics --------------------------------------------------------------

@given(st.lists(lengths, min_size=1, max_size=6), st.data())
@SETTINGS
def test_planar_arm_closed_form(link_lengths, data):
    chain = K.planar_arm(link_lengths)
    q = np.array(data.draw(st.lists(angles, min_size=len(link_lengths), max_size=len(link_lengths))))
    cumulative = np.cumsum(q)
    vectors = np.array(link_lengths)[:, None] * np.stack((np.cos(cumulative), np.sin(cumulative)), axis=-1)
    # Joint k sits at the sum of the first k-1 link vectors, the hand at all of them.
    joints_xy = np.concatenate(([[0.0, 0.0]], np.cumsum(vectors, axis=0)))
    frames = chain.forward(q, with_tool=True)
    np.testing.assert_allclose(frames[1:, :2, 3], joints_xy, atol=1e-12)
    np.testing.assert_allclose(frames[:, 2, 3], 0.0, atol=0)
    np.testing.assert_allclose(chain.tool_pose(q)[:2, 3], joints_xy[-1], atol=1e-12)
    # The hand's x-axis points along the last link.
    np.testing.assert_allclose(chain.tool_pose(q)[:2, 0], [math.cos(cumulative[-1]), math.sin(cumulative[-1])], atol=1e-12)


def test_planar_3r_preset_is_table_b3():
    chain = PRESETS["planar_3r"]
    assert [j.name for j in chain.joints] == ["A", "B", "C"]
    assert [j.a for j in chain.joints] == [0.0, 1.0, 1.0]
    assert all(j.alpha == 0 and j.d == 0 and j.theta == 0 for j in chain.joints)
    np.testing.assert_allclose(chain.tool_pose([0.0, 0.0, 0.0])[:3, 3], [3.0, 0.0, 0.0])
    np.testing.assert_allclose(chain.tool_pose([math.pi / 2, 0.0, -math.pi / 2])[:3, 3], [1.0, 2.0, 0.0], atol=1e-15)


def test_forward_shapes_and_batching():
    chain = PRESETS["ur5"]
    rng = np.random.default_rng(1)
    q = random_q(chain, rng, (2, 3))
    frames = chain.forward(q)
    assert frames.shape == (2, 3, 7, 4, 4)
    assert chain.forward(q, with_tool=True).shape == (2, 3, 8, 4, 4)
    assert chain.forward(q[0, 0]).shape == (7, 4, 4)
    assert chain.tool_pose(q).shape == (2, 3, 4, 4)
    assert chain.jacobian(q).shape == (2, 3, 6, 6)
    assert chain.link_transforms(q).shape == (2, 3, 6, 4, 4)
    for index in np.ndindex(2, 3):
        np.testing.assert_allclose(frames[index], chain.forward(q[index]), atol=1e-15)
    np.testing.assert_array_equal(frames[..., 0, :, :], np.broadcast_to(np.eye(4), (2, 3, 4, 4)))


def test_forward_equals_the_product_of_link_transforms():
    rng = np.random.default_rng(2)
    for chain in PRESETS.values():
        chain = chain.replace(base=rigid(rng), tool=rigid(rng))
        q = random_q(chain, rng)
        links = chain.link_transforms(q)
        expected = [chain.base]
        for link in links:
            expected.append(expected[-1] @ link)
        expected.append(expected[-1] @ chain.tool)
        np.testing.assert_allclose(chain.forward(q, with_tool=True), np.array(expected), atol=1e-13)


def test_ten_thousand_configurations_of_a_six_joint_arm():
    chain = PRESETS["puma560"]
    rng = np.random.default_rng(3)
    q = random_q(chain, rng, (10_000,))
    poses = chain.tool_pose(q)
    jac = chain.jacobian(q)
    assert poses.shape == (10_000, 4, 4) and jac.shape == (10_000, 6, 6)
    for i in rng.integers(0, 10_000, 5):
        np.testing.assert_allclose(poses[i], chain.tool_pose(q[i]), atol=1e-15)
        np.testing.assert_allclose(jac[i], chain.jacobian(q[i]), atol=1e-15)
    rot = poses[:, :3, :3]
    np.testing.assert_allclose(rot @ np.swapaxes(rot, -1, -2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-12)


def test_joint_variable_adds_to_theta_or_d():
    revolute = DHChain((Joint(a=1.0, theta=0.3),), "standard")
    np.testing.assert_allclose(revolute.tool_pose([0.2]), K.link_transform(1.0, 0, 0, 0.5, "standard"))
    prismatic = DHChain((Joint(d=0.5, theta=0.3, type="prismatic"),), "modified")
    np.testing.assert_allclose(prismatic.tool_pose([0.25]), K.link_transform(0, 0, 0.75, 0.3))
    stanford = PRESETS["stanford"]
    q = np.array([0.1, -0.4, 0.5, 0.3, 0.2, -0.1])
    step = np.array([0, 0, 0.1, 0, 0, 0])
    moved = stanford.forward(q + step)[3, :3, 3] - stanford.forward(q)[3, :3, 3]
    # A prismatic joint slides its link along the axis it acts on (frame 2's z).
    np.testing.assert_allclose(moved, 0.1 * stanford.forward(q)[2, :3, 2], atol=1e-15)


# --- the book's ball-and-socket arm (Table B.4) ---------------------------------------

def test_ball_and_socket_arm_geometry_and_gimbal_lock():
    chain = K.ball_and_socket_arm(la=1.5, lb=0.8, lc=0.4)
    assert [j.name for j in chain.joints] == ["A", "B1", "B2", "B3", "C"]
    frames = chain.forward(np.zeros(5), with_tool=True)
    # B1, B2, B3 share one point at distance LA from A; C is LB beyond.
    np.testing.assert_allclose(frames[2:5, :3, 3], np.broadcast_to([1.5, 0, 0], (3, 3)), atol=1e-15)
    assert np.linalg.norm(frames[5, :3, 3] - frames[4, :3, 3]) == pytest.approx(0.8)
    assert np.linalg.norm(frames[6, :3, 3] - frames[5, :3, 3]) == pytest.approx(0.4)
    axes = frames[2:5, :3, 2]
    # B2's 90 degree offset keeps the three ball axes perpendicular ...
    np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-15)
    assert np.linalg.matrix_rank(chain.jacobian(np.zeros(5))[3:]) == 3
    # ... undoing it puts B1 and B3 on one line: the gimbal lock of B.4.3.
    locked = chain.forward([0.0, 0.0, -math.pi / 2, 0.0, 0.0])
    assert abs(locked[2, :3, 2] @ locked[4, :3, 2]) == pytest.approx(1.0)
    assert np.linalg.matrix_rank(chain.jacobian([0.0, 0.0, -math.pi / 2, 0.0, 0.0])[3:], tol=1e-9) == 2


# --- the geometric Jacobian -------------------------------------------------------------

def numeric_jacobian(chain, q, h=1e-6):
    columns = []
    for i in range(chain.n):
        dq = np.zeros(chain.n)
        dq[i] = h
        plus, minus = chain.tool_pose(q + dq), chain.tool_pose(q - dq)
        velocity = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        # dR/dq R^T is the skew matrix of the angular velocity per unit rate.
        omega_hat = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ chain.tool_pose(q)[:3, :3].T
        omega = np.array([omega_hat[2, 1] - omega_hat[1, 2], omega_hat[0, 2] - omega_hat[2, 0],
                          omega_hat[1, 0] - omega_hat[0, 1]]) / 2
        columns.append(np.concatenate((velocity, omega)))
    return np.array(columns).T


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_jacobian_matches_finite_differences(name):
    rng = np.random.default_rng(sorted(PRESETS).index(name))
    chain = PRESETS[name]
    for trial in range(4):
        tried = chain if trial == 0 else chain.replace(base=rigid(rng), tool=rigid(rng))
        q = random_q(tried, rng)
        np.testing.assert_allclose(tried.jacobian(q), numeric_jacobian(tried, q), atol=1e-8)


def test_jacobian_of_a_prismatic_joint():
    chain = DHChain((Joint(a=0.3, alpha=0.7, type="prismatic"), Joint(a=0.5, d=0.2)), "modified")
    q = np.array([0.4, 1.1])
    jac = chain.jacobian(q)
    np.testing.assert_allclose(jac[:3, 0], chain.forward(q)[1, :3, 2])
    np.testing.assert_array_equal(jac[3:, 0], 0.0)
    np.testing.assert_allclose(jac, numeric_jacobian(chain, q), atol=1e-8)


# --- standard versus modified -----------------------------------------------------------

@given(l1=lengths, l2=lengths, t1=angles, t2=angles)
@SETTINGS
def test_two_link_planar_arm_in_both_conventions(l1, l2, t1, t2):
    # Written by hand: standard rows carry each link's own length; modified
    # rows carry the length leading to the joint, and the last link is the tool.
    standard = DHChain((Joint(a=l1), Joint(a=l2)), "standard")
    modified = DHChain((Joint(), Joint(a=l1)), "modified", tool=trans(x=l2))
    q = [t1, t2]
    np.testing.assert_allclose(standard.tool_pose(q), modified.tool_pose(q), atol=1e-12)
    np.testing.assert_allclose(standard.tool_pose(q)[:2, 3],
                               [l1 * math.cos(t1) + l2 * math.cos(t1 + t2), l1 * math.sin(t1) + l2 * math.sin(t1 + t2)],
                               atol=1e-12)
    np.testing.assert_allclose(standard.jacobian(q), modified.jacobian(q), atol=1e-12)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_converted_chain_has_the_same_tool_and_axes(name):
    chain = PRESETS[name]
    other = chain.converted("standard" if chain.convention == "modified" else "modified")
    assert other.convention != chain.convention and other.converted(other.convention) is other
    rng = np.random.default_rng(5)
    q = random_q(chain, rng, (6,))
    np.testing.assert_allclose(other.tool_pose(q), chain.tool_pose(q), atol=1e-13)
    np.testing.assert_allclose(other.jacobian(q), chain.jacobian(q), atol=1e-13)
    back = other.converted(chain.convention)
    np.testing.assert_allclose(back.tool_pose(q), chain.tool_pose(q), atol=1e-13)
    # Joint axes: z of frames 1..n (modified) are z of frames 0..n-1 (standard).
    modified, standard = (chain, other) if chain.convention == "modified" else (other, chain)
    np.testing.assert_allclose(modified.forward(q)[..., 1:, :3, 2], standard.forward(q)[..., :-1, :3, 2], atol=1e-13)


# --- reference poses from the Robotics Toolbox ------------------------------------------

REFERENCES = {
    "puma560": (RTB_PUMA560, np.eye(4)),
    "ur5": (RTB_UR5, np.eye(4)),
    "panda": (RTB_PANDA, hand()),
    "stanford": (RTB_STANFORD, np.eye(4)),
}


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_presets_match_robotics_toolbox(name):
    reference, extra_tool = REFERENCES[name]
    chain = PRESETS[name]
    chain = chain.replace(tool=chain.tool @ extra_tool)
    q = np.array(reference["q"])
    np.testing.assert_allclose(chain.tool_pose(q), np.array(reference["poses"]), rtol=0, atol=1e-9)
    np.testing.assert_allclose(chain.jacobian(q[1]), np.array(reference["jacobian"]), rtol=0, atol=1e-9)


def test_preset_tables_as_published():
    ur5 = PRESETS["ur5"]
    assert [j.d for j in ur5.joints] == [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    assert [j.a for j in ur5.joints] == [0, -0.425, -0.39225, 0, 0, 0]
    assert [j.alpha for j in ur5.joints] == [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    panda = PRESETS["panda"]
    assert panda.convention == "modified"
    assert [j.a for j in panda.joints] == [0, 0, 0, 0.0825, -0.0825, 0, 0.088]
    assert [j.d for j in panda.joints] == [0.333, 0, 0.316, 0, 0.384, 0, 0]
    np.testing.assert_array_equal(panda.tool, trans(z=0.107))
    assert PRESETS["puma560"].convention == PRESETS["stanford"].convention == "standard"
    assert [j.type for j in PRESETS["stanford"].joints].count("prismatic") == 1


# --- limits ----------------------------------------------------------------------------

def test_within_limits_and_clamp():
    panda = PRESETS["panda"]
    inside = np.array([0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0])
    outside = inside.copy()
    outside[3] = 0.0  # joint 4 must stay below -0.0698
    assert panda.within_limits(inside) and not panda.within_limits(outside)
    np.testing.assert_array_equal(panda.within_limits(np.stack((inside, outside))), [True, False])
    assert panda.within_limits(panda.clamp(outside))
    assert panda.within_limits(panda.lower) and panda.within_limits(panda.upper)
    assert PRESETS["planar_3r"].within_limits([1e300, -1e300, 0.0])
    locked = DHChain((Joint(min=0.5, max=0.5),))
    assert locked.within_limits([0.5]) and not locked.within_limits([0.5000001])


# --- JSON and CSV --------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(PRESETS))
def test_json_round_trip_is_exact(name):
    rng = np.random.default_rng(7)
    chain = PRESETS[name].replace(base=rigid(rng), tool=rigid(rng))
    text = chain.to_json()
    assert "Infinity" not in text and "NaN" not in text  # strict JSON for other readers
    again = DHChain.from_json(text)
    assert again == chain and hash(again) == hash(chain)
    assert K.from_json(chain.to_dict()) == chain
    assert K.from_json(json.loads(K.to_json(chain, indent=None))) == chain
    np.testing.assert_array_equal(again.base, chain.base)
    assert [j.min for j in again.joints] == [j.min for j in chain.joints]


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_csv_round_trip_is_exact(name):
    chain = PRESETS[name]
    text = K.to_csv(chain)
    assert text.splitlines()[0] == "name,type,a,alpha,d,theta,min,max"
    again = K.from_csv(text, chain.convention, chain.base, chain.tool, chain.name)
    assert again == chain
    assert again.joints == chain.joints


def test_hand_written_json_and_csv():
    doc = {"convention": "standard",
           "joints": [{"name": "shoulder", "type": "revolute", "a": 1.0, "alpha": 0.0, "d": 0.0, "theta": 0.0,
                       "min": -1.0, "max": 1.0},
                      {"name": "slide", "type": "prismatic", "a": 0.0, "alpha": 0.0, "d": 0.1, "theta": 0.0,
                       "min": 0.0, "max": 0.5}]}
    chain = K.from_json(json.dumps(doc))
    np.testing.assert_array_equal(chain.base, np.eye(4))
    np.testing.assert_array_equal(chain.tool, np.eye(4))
    assert chain.joints[1] == Joint(d=0.1, type="prismatic", min=0.0, max=0.5, name="slide")
    text = 'name,type,a,alpha,d,theta,min,max\n"elbow, left",revolute,0.5,0,0,0.25,,\n'
    chain = K.from_csv(text)
    assert chain.joints[0].name == "elbow, left" and chain.joints[0].theta == 0.25
    assert chain.joints[0].min == -math.inf and chain.joints[0].max == math.inf
    assert K.from_csv(K.to_csv(chain)) == chain
    minimal = K.from_csv("a,alpha,d,theta\n1,0,0,0\n2,0,0,0\n")
    assert [j.a for j in minimal.joints] == [1.0, 2.0] and minimal.joints[0].type == "revolute"


# --- bad input ---------------------------------------------------------------------------

def test_bad_tables_raise_clear_errors():
    with pytest.raises(InvalidInputError, match="at least one joint"):
        DHChain(())
    with pytest.raises(InvalidInputError, match="at least one joint"):
        K.from_json('{"convention": "modified", "joints": []}')
    with pytest.raises(InvalidInputError, match="at least one joint"):
        K.from_csv("name,type,a,alpha,d,theta,min,max\n")
    with pytest.raises(InvalidInputError, match="CSV DH table is empty"):
        K.from_csv("")
    with pytest.raises(InvalidInputError, match="a must be finite"):
        Joint(a=math.nan)
    with pytest.raises(InvalidInputError, match="joint 1: joint 'j2': d must be finite"):
        DHChain.from_dict({"joints": [{"a": 0.0}, {"name": "j2", "d": math.inf}]})
    with pytest.raises(InvalidInputError, match="theta must be finite"):
        K.from_json('{"joints": [{"theta": NaN}]}')
    with pytest.raises(InvalidInputError, match=r"min \(1.0\) is greater than max \(-1.0\)"):
        Joint(min=1.0, max=-1.0)
    with pytest.raises(InvalidInputError, match="min is NaN"):
        Joint(min=math.nan)
    with pytest.raises(InvalidInputError, match="type must be 'revolute' or 'prismatic'"):
        Joint(type="spherical")
    with pytest.raises(InvalidInputError, match="convention must be"):
        DHChain((Joint(),), "dh")
    with pytest.raises(InvalidInputError, match=r"unknown key\(s\) \['offset'\]"):
        K.from_json({"joints": [{"a": 1.0, "offset": 0.2}]})
    with pytest.raises(InvalidInputError, match="not valid JSON"):
        K.from_json("{joints: ")
    with pytest.raises(InvalidInputError, match="no 'joints' list"):
        K.from_json({"convention": "modified"})
    with pytest.raises(InvalidInputError, match="a must be a number"):
        K.from_json({"joints": [{"a": "one"}]})
    with pytest.raises(InvalidInputError, match="alpha must be a number, got None"):
        K.from_json('{"joints": [{"alpha": null}]}')
    assert K.from_json('{"joints": [{"min": null, "name": null}]}').joints[0] == Joint()
    with pytest.raises(InvalidInputError, match="last row"):
        DHChain((Joint(),), base=2 * np.eye(4))
    with pytest.raises(InvalidInputError, match="tool must have trailing shape"):
        DHChain((Joint(),), tool=np.eye(3))
    with pytest.raises(InvalidInputError, match="tool contains NaN"):
        K.from_json({"joints": [{}], "tool": [[math.nan] * 4] * 4})
    with pytest.raises(InvalidInputError, match="missing \\['theta'\\]"):
        K.from_csv("a,alpha,d\n1,0,0\n")
    with pytest.raises(InvalidInputError, match="row 1 has 3 cells"):
        K.from_csv("a,alpha,d,theta\n1,0,0\n")


def test_bad_joint_vectors():
    chain = PRESETS["ur5"]
    with pytest.raises(InvalidInputError, match=r"q must have trailing shape \(6\)"):
        chain.forward(np.zeros(5))
    with pytest.raises(InvalidInputError, match=r"q must have trailing shape \(6\)"):
        chain.jacobian(0.0)
    with pytest.raises(InvalidInputError, match="q contains NaN"):
        chain.tool_pose([0, 0, 0, 0, 0, math.nan])


def test_chains_are_immutable():
    chain = PRESETS["ur5"]
    with pytest.raises(AttributeError):
        chain.convention = "modified"
    with pytest.raises(AttributeError):
        chain.joints[0].a = 1.0
    with pytest.raises(ValueError):
        chain.base[0, 3] = 1.0
    base = np.eye(4)
    moved = chain.replace(base=base)
    base[0, 3] = 5.0  # the chain keeps its own copy
    assert moved.base[0, 3] == 0.0 and moved == chain


# --- ball-and-socket joints (B.4.3) and gimbal lock ---------------------------------------

def test_ball_and_socket_joints_are_table_b4_rows():
    b1, b2, b3 = K.ball_and_socket_joints(a=0.7, alpha=0.3, d=-0.2, name="S",
                                          limits=[(-1.0, 1.0), (None, 0.5), (-2.0, None)])
    assert [j.name for j in (b1, b2, b3)] == ["S1", "S2", "S3"]
    assert all(j.type == "revolute" for j in (b1, b2, b3))
    # The incoming link, then two zero-length links of 90 degree twist; the
    # middle joint carries Table B.4's 90 + theta_B2.
    assert [(j.a, j.alpha, j.d, j.theta) for j in (b1, b2, b3)] == [
        (0.7, 0.3, -0.2, 0.0), (0.0, math.pi / 2, 0.0, math.pi / 2), (0.0, math.pi / 2, 0.0, 0.0)]
    assert [(j.min, j.max) for j in (b1, b2, b3)] == [(-1.0, 1.0), (-math.inf, 0.5), (-2.0, math.inf)]
    with pytest.raises(InvalidInputError, match="three"):
        K.ball_and_socket_joints(limits=[(0, 1)])
    with pytest.raises(InvalidInputError, match="three"):
        K.ball_and_socket_joints(limits=5)
    with pytest.raises(InvalidInputError, match="name"):
        K.ball_and_socket_joints(name=3)
    with pytest.raises(InvalidInputError, match="a must be finite"):
        K.ball_and_socket_joints(a=math.inf)


def test_ball_and_socket_arm_is_unchanged_by_the_refactor():
    # The table as it was written out by hand before ball_and_socket_joints.
    half = math.pi / 2
    by_hand = DHChain((Joint(name="A"), Joint(a=1.5, name="B1"), Joint(alpha=half, theta=half, name="B2"),
                       Joint(alpha=half, name="B3"), Joint(a=0.8, name="C")),
                      "modified", tool=trans(x=0.4), name="ball-and-socket arm (Table B.4)")
    assert K.ball_and_socket_arm(1.5, 0.8, 0.4) == by_hand


@given(a=lengths, alpha=angles, d=angles, q=st.lists(angles, min_size=3, max_size=3))
@SETTINGS
def test_ball_axes_meet_and_lock_only_when_the_middle_angle_aligns_them(a, alpha, d, q):
    chain = DHChain(K.ball_and_socket_joints(a=a, alpha=alpha, d=d), "modified", base=rigid(np.random.default_rng(0)))
    frames = chain.forward(q)
    # Zero-length links: the three frames share one origin.
    np.testing.assert_allclose(frames[2:, :3, 3], np.broadcast_to(frames[1, :3, 3], (2, 3)), atol=1e-12)
    axes = frames[1:, :3, 2]
    # By hand: z_1 . (z_2 x z_3) = sin(90 deg + q_2) = cos q_2, whatever q_1, q_3.
    assert np.linalg.det(axes) == pytest.approx(math.cos(q[1]), abs=1e-12)
    expected_locked = abs(math.cos(q[1])) <= 1e-6
    assert bool(K.gimbal_locked(chain, q, tolerance=1e-6)) == expected_locked
    assert int(chain.rotational_rank(q, tolerance=1e-6)) == (2 if expected_locked else 3)


def test_middle_offset_is_what_keeps_q_zero_out_of_gimbal_lock():
    offset = DHChain(K.ball_and_socket_joints(), "modified")
    plain = DHChain(K.ball_and_socket_joints(middle_offset=0.0), "modified")
    assert not K.gimbal_locked(offset, np.zeros(3))
    assert K.gimbal_locked(plain, np.zeros(3))
    # Without the offset the first and third axes are one line (B.4.3).
    z = plain.forward(np.zeros(3))[1:, :3, 2]
    assert abs(z[0] @ z[2]) == pytest.approx(1.0, abs=1e-15)
    assert int(plain.rotational_rank(np.zeros(3))) == 2
    # Batched: turning the middle joint a quarter turn swaps the two.
    q = np.array([[0.0, 0.0, 0.0], [0.3, -math.pi / 2, 1.0], [0.3, math.pi / 2, 1.0]])
    np.testing.assert_array_equal(K.gimbal_locked(offset, q), [False, True, True])
    np.testing.assert_array_equal(K.gimbal_locked(plain, q), [True, False, False])


def test_gimbal_lock_of_the_ball_inside_the_arm():
    arm = K.ball_and_socket_arm()
    ball = ("B1", "B2", "B3")
    assert not K.gimbal_locked(arm, np.zeros(5), ball)
    assert K.gimbal_locked(arm, [0.4, 1.0, -math.pi / 2, -0.3, 0.2], ball)
    assert K.gimbal_locked(arm, [0.4, 1.0, -math.pi / 2, -0.3, 0.2], [1, 2, -2])
    # At q = 0 the hinge A is parallel to B1 (zero twist between them) and
    # C to B3 (likewise), while B1 and B3 are perpendicular.
    z = arm.forward(np.zeros(5))[1:, :3, 2]
    assert abs(z[0] @ z[1]) == pytest.approx(1.0) and abs(z[3] @ z[4]) == pytest.approx(1.0)
    assert K.gimbal_locked(arm, np.zeros(5), ["A", "B1"])
    assert K.gimbal_locked(arm, np.zeros(5), ["B3", "C"])
    assert not K.gimbal_locked(arm, np.zeros(5), ["A", "B3"])
    # Over all five joints the rank is at most 3, which counts as full.
    assert not K.gimbal_locked(arm, np.zeros(5))


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_rotational_rank_against_numpy_matrix_rank(name):
    chain = PRESETS[name]
    rng = np.random.default_rng(9)
    q = random_q(chain, rng, (5,))
    angular = chain.jacobian(q)[..., 3:, :]
    np.testing.assert_array_equal(chain.rotational_rank(q), np.linalg.matrix_rank(angular, tol=1e-9))
    np.testing.assert_array_equal(chain.rotational_rank(q, [0, 1]),
                                  np.linalg.matrix_rank(angular[..., :2], tol=1e-9))


def test_gimbal_lock_of_planar_and_prismatic_selections():
    planar = PRESETS["planar_3r"]
    assert K.gimbal_locked(planar, np.array([0.3, 0.2, 0.1]))
    assert not K.gimbal_locked(planar, np.array([0.3, 0.2, 0.1]), ["B"])
    stanford = PRESETS["stanford"]
    q = np.array([0.1, 0.2, 0.5, 0.3, 0.4, 0.5])
    assert int(stanford.rotational_rank(q, [2])) == 0
    assert not K.gimbal_locked(stanford, q, [2])  # a slider has no rotation to lose
    assert not K.gimbal_locked(stanford, q, [0, 1, 2])


def test_bad_joint_selections():
    arm = K.ball_and_socket_arm()
    for joints, message in ((["X"], "named 'X'"), ([5], "out of range"), ([1, 1], "twice"), ([], "no joint"),
                            ([True], "names or indices"), ([1.0], "names or indices")):
        with pytest.raises(InvalidInputError, match=message):
            K.gimbal_locked(arm, np.zeros(5), joints)
    with pytest.raises(InvalidInputError, match="tolerance"):
        arm.rotational_rank(np.zeros(5), tolerance=-1.0)
    with pytest.raises(InvalidInputError, match="q must have trailing shape"):
        K.gimbal_locked(arm, np.zeros(4))
