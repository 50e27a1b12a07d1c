//! The node's wiring, in one place: parse the command line and parameters, create the node
//! (with rosout), its QoS, topics, actions and services, then run one loop until SIGINT or
//! SIGTERM, so DDS can announce the exit. What each message means is [`super::core`]'s.

mod actions;
mod io;
mod services;

use super::clock::Clock;
use super::core::{NodeCore, Output};
use super::lifecycle::State;
use super::msgs::{
    ClockMsg, DetectedObjectArray, Detection3DArray, LabelInfo, OccupancyGridMsg, OccupancyGridUpdate, Odometry, PACKAGE, PoseStamped,
    StringMsg, TfMessage,
};
use super::param_service;
use super::params::{Logging, NodeParams, Override, Resolved, parse_ros_args, resolve_params, resolve_topic};
use super::security::{self, Security};
use crate::model::Model;
use futures::stream::{LocalBoxStream, StreamExt};
use io::{Event, Io};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile, log::LogLevel};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Sensor streams (detections, pose): best effort and shallow. A best-effort subscription
/// matches both reliable and best-effort publishers, and a late sample is worth less than the
/// next one.
const SENSOR_QOS: QosProfile =
    QosProfile::subscription_default().reliability_best_effort().durability(Durability::Volatile).history(History::KeepLast { depth: 5 });

/// Commands (target): reliable, so a target is never lost; volatile, so it matches every publisher.
const COMMAND_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });

/// The map: reliable and transient local with depth 1, as slam_toolbox and map_server publish
/// it, so the node gets the current map at once however late it starts. LabelInfo likewise.
const MAP_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::TransientLocal)
    .history(History::KeepLast { depth: 1 });

/// `/tf`, as tf2_ros listens: reliable, volatile, a deep queue (many frames a message).
const TF_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 100 });

/// `/tf_static`, as tf2_ros listens: reliable and transient local, so a late joiner gets every
/// static transform (each broadcaster keeps its last message).
const TF_STATIC_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::TransientLocal)
    .history(History::KeepLast { depth: 100 });

/// Outputs (goal_pose, ~/subgoal, ~/status, ~/regions): reliable and transient-local with depth 1, so a
/// late subscriber (Nav2 starting after us, RViz) gets the current goal at once; such a
/// publisher matches volatile subscriptions too.
const LATCHED_QOS: QosProfile = QosProfile::publisher_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::TransientLocal)
    .history(History::KeepLast { depth: 1 });

/// `/diagnostics`, as diagnostic_updater publishes it: reliable, volatile, depth 10.
const DIAGNOSTICS_QOS: QosProfile = QosProfile::publisher_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });

/// Services, and actions' services and feedback, as rclcpp's defaults: reliable, volatile, depth 10.
const SERVICE_QOS: QosProfile = QosProfile::publisher_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });

/// Map updates, and maps from a publisher that does not latch: reliable, volatile, depth 10
/// (a volatile subscription matches latched and volatile publishers alike).
const UPDATES_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });

/// `/clock`, as rclcpp's time source subscribes: best effort, volatile, depth 1.
const CLOCK_QOS: QosProfile =
    QosProfile::subscription_default().reliability_best_effort().durability(Durability::Volatile).history(History::KeepLast { depth: 1 });

/// An action's status topic, as rcl_action's: reliable and transient local, depth 1.
const ACTION_STATUS_QOS: QosProfile = LATCHED_QOS;

/// Runs the node with the process's arguments; the exit code says how it ended.
pub fn main(args: Vec<String>) -> ExitCode {
    match setup(&args) {
        Ok(settings) => {
            let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
                Ok(r) => r,
                Err(e) => return fail(1, &format!("cannot start the async runtime: {e}")),
            };
            let local = tokio::task::LocalSet::new();
            match local.block_on(&runtime, run(settings)) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => fail(1, &e),
            }
        }
        Err((code, message)) => fail(code, &message),
    }
}

fn fail(code: u8, message: &str) -> ExitCode {
    eprintln!("srgnav_node: error: {message}");
    ExitCode::from(code)
}

/// Resolved node, topic, action and service names.
struct Names {
    namespace: String,
    node: String,
    /// The node's fully qualified name (`/ns/node`), the base of its services.
    full: String,
    detections: String,
    pose: String,
    target: String,
    goal: String,
    subgoal: String,
    status: String,
    regions: String,
    frontiers: String,
    map: String,
    /// `<map>_updates`, where map_msgs/OccupancyGridUpdate patches come (RViz's convention).
    map_updates: String,
    label_info: String,
    tf: String,
    tf_static: String,
    diagnostics: String,
    clock: String,
    navigate_to_pose: String,
    find_object: String,
    security: Security,
}

/// What the node starts from: its parameters, names, clock and (unless managed) its core.
struct Settings {
    params: NodeParams,
    /// What the parameters given but not taken were, to log once the node is up.
    warnings: Vec<String>,
    logging: Logging,
    names: Names,
    clock: Clock,
    core: Option<Managed>,
}

/// The core and the model identity it was built with.
pub(super) struct Managed {
    core: NodeCore,
    model: Vec<(String, String)>,
}

/// The node's name in code, which `-r __node:=` replaces.
const DEFAULT_NAME: &str = "srgnav";

fn setup(args: &[String]) -> Result<Settings, (u8, String)> {
    let mut ros = parse_ros_args(args).map_err(|e| (2, e.to_string()))?;
    // installed by colcon, the package's shipped model is the default: first, so that any file or
    // `-p` gives another
    if let Some(model) = installed_model() {
        // quoted: `-p` values are read as YAML, and a path may hold `: ` or ` #`
        let quoted = format!("'{}'", model.display().to_string().replace('\'', "''"));
        ros.overrides.insert(0, Override::Value("model_path".into(), quoted));
    }
    let node = ros.node_name(DEFAULT_NAME);
    let namespace = ros.namespace(DEFAULT_NAME);
    let full = format!("{}/{node}", namespace.trim_end_matches('/'));
    let Resolved { params, warnings } = resolve_params(&ros, &full).map_err(|e| (2, e.to_string()))?;
    let remaps = ros.topic_remaps(&node);
    let security = security::resolve(|name| std::env::var(name).ok(), ros.enclave.as_deref()).map_err(|e| (2, e.to_string()))?;
    let topic = |name: &str| resolve_topic(name, &namespace, &node, &remaps);
    let names = Names {
        detections: topic(&params.detections_topic),
        pose: topic(&params.pose_topic),
        target: topic(&params.target_topic),
        goal: topic(&params.goal_topic),
        subgoal: topic("~/subgoal"),
        status: topic("~/status"),
        regions: topic("~/regions"),
        frontiers: topic("~/frontiers"),
        map: topic(&params.map_topic),
        map_updates: format!("{}_updates", topic(&params.map_topic)),
        label_info: topic(&params.label_info_topic),
        tf: topic("/tf"),
        tf_static: topic("/tf_static"),
        diagnostics: topic("/diagnostics"),
        clock: topic("/clock"),
        navigate_to_pose: topic(&params.navigate_to_pose_action),
        find_object: topic(&params.find_object_action),
        security,
        full,
        namespace,
        node,
    };
    let clock = if params.use_sim_time { Clock::simulated() } else { Clock::system() };
    // a managed node loads its model when configured; any other at once, so that a bad model
    // or parameter ends it before it joins the graph
    let core = if params.lifecycle { None } else { Some(configure(&params, &clock).map_err(|e| (e.0, e.1))?) };
    Ok(Settings { params, warnings, logging: ros.logging.clone(), names, clock, core })
}

/// The model the `srgnav` package installed beside this executable (`<prefix>/lib/srgnav/` ->
/// `<prefix>/share/srgnav/models/`), if this is the installed node.
/// The path it was started by comes first: `current_exe` resolves the links a
/// `colcon build --symlink-install` makes into the build tree.
fn installed_model() -> Option<std::path::PathBuf> {
    let started_as = std::env::args_os().next().map(std::path::PathBuf::from).filter(|p| p.is_absolute());
    [started_as, std::env::current_exe().ok()].into_iter().flatten().find_map(|exe| {
        let dir = exe.parent()?;
        let model = dir.parent()?.parent()?.join("share/srgnav/models/default_model.json");
        (dir.ends_with("lib/srgnav") && model.is_file()).then_some(model)
    })
}

/// Loads the model and builds the core, as start or the lifecycle's configure does.
pub(super) fn configure(params: &NodeParams, clock: &Clock) -> Result<Managed, (u8, String)> {
    let path = std::path::Path::new(&params.model_path);
    let model = Model::load(path).map_err(|e| (1, e.to_string()))?;
    let sha = crate::model::sha256_file(path).map_err(|e| (1, format!("model {}: {e}", path.display())))?;
    let core = NodeCore::new(params.clone(), model).map_err(|e| (2, e.to_string()))?.with_clock(clock.clone());
    Ok(Managed { core, model: vec![("model_path".into(), params.model_path.clone()), ("model_sha256".into(), sha)] })
}

/// The context options with the enclave's security (SROS2 keys are not encrypted, so the key
/// file's password is empty), or an error when this build has no DDS security to give.
fn secured(options: ContextOptions, security: &Security) -> Result<ContextOptions, String> {
    match security {
        #[cfg(feature = "sros2")]
        Security::Enclave(dir) => Ok(options.enable_security(dir, String::new())),
        #[cfg(not(feature = "sros2"))]
        Security::Enclave(dir) => Err(format!(
            "ROS_SECURITY_ENABLE is true (enclave {}), but this srgnav_node was built without DDS security: build it with `--features sros2`",
            dir.display()
        )),
        Security::Off | Security::Unsecured(_) => Ok(options),
    }
}

fn dds<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> String + '_ {
    move |e| format!("{what}: {e:?}")
}

fn topic(node: &mut Node, name: &str, package: &str, ty: &str, qos: &QosProfile) -> Result<ros2_client::dds::rustdds::Topic, String> {
    let parsed = Name::parse(name).map_err(dds(name))?;
    node.create_topic(&parsed, MessageTypeName::new(package, ty), qos).map_err(dds(name))
}

async fn run(settings: Settings) -> Result<(), String> {
    let Settings { params, warnings, logging, names, clock, core } = settings;
    // ROS_DOMAIN_ID as every ROS 2 node reads it (ros2-client's default is domain 0)
    let domain = match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => v.trim().parse::<u16>().map_err(|_| format!("ROS_DOMAIN_ID `{v}` is not a domain number"))?,
        _ => 0,
    };
    let options = secured(ContextOptions::new().domain_id(domain), &names.security)?;
    let context = Context::with_options(options).map_err(dds("creating the DDS context (with its security, if on)"))?;
    let node_name = NodeName::new(&names.namespace, &names.node).map_err(dds("node name"))?;
    // the parameter services are ours (services.rs): ros2-client's cannot describe parameters
    // ros2-client's parameter store holds a copy of every parameter, only so that it announces
    // changes on /parameter_events (it has use_sim_time of its own)
    let node_options = param_service::SPECS
        .iter()
        .filter(|spec| spec.name != "use_sim_time")
        .filter_map(|spec| Some((spec.name, param_service::get(&params, spec.name)?)))
        .fold(NodeOptions::new(), |options, (name, value)| options.declare_parameter(name, services::client_value(value)))
        .enable_rosout(logging.rosout)
        .start_parameter_services(false);
    let mut node = context.new_node(node_name, node_options).map_err(dds("creating the node"))?;
    let spinner = node.spinner().map_err(dds("node spinner"))?;
    tokio::task::spawn_local(async move {
        let _ = spinner.spin().await;
    });

    let vision = params.detections_type == "vision_msgs";
    let (srgnav_detections_sub, vision_detections_sub, label_info_sub);
    let mut detections: LocalBoxStream<_> = if vision {
        let t = topic(&mut node, &names.detections, "vision_msgs", "Detection3DArray", &SENSOR_QOS)?;
        vision_detections_sub = node.create_subscription::<Detection3DArray>(&t, Some(SENSOR_QOS)).map_err(dds("detections"))?;
        vision_detections_sub.async_stream().map(|r| r.map(|(m, i)| (Frame::Vision(m), i.publisher_gid().to_bytes16()))).boxed_local()
    } else {
        let t = topic(&mut node, &names.detections, PACKAGE, "DetectedObjectArray", &SENSOR_QOS)?;
        srgnav_detections_sub = node.create_subscription::<DetectedObjectArray>(&t, Some(SENSOR_QOS)).map_err(dds("detections"))?;
        srgnav_detections_sub.async_stream().map(|r| r.map(|(m, i)| (Frame::Srgnav(m), i.publisher_gid().to_bytes16()))).boxed_local()
    };
    let mut label_infos: LocalBoxStream<_> = if vision {
        let t = topic(&mut node, &names.label_info, "vision_msgs", "LabelInfo", &MAP_QOS)?;
        label_info_sub = node.create_subscription::<LabelInfo>(&t, Some(MAP_QOS)).map_err(dds("label_info"))?;
        label_info_sub.async_stream().boxed_local()
    } else {
        futures::stream::pending().boxed_local()
    };
    let uses_tf = vision || params.pose_type == "tf";
    let (tf_sub, tf_static_sub);
    let (mut tfs, mut tf_statics): (LocalBoxStream<_>, LocalBoxStream<_>) = if uses_tf {
        let t = topic(&mut node, &names.tf, "tf2_msgs", "TFMessage", &TF_QOS)?;
        tf_sub = node.create_subscription::<TfMessage>(&t, Some(TF_QOS)).map_err(dds("/tf"))?;
        let s = topic(&mut node, &names.tf_static, "tf2_msgs", "TFMessage", &TF_STATIC_QOS)?;
        tf_static_sub = node.create_subscription::<TfMessage>(&s, Some(TF_STATIC_QOS)).map_err(dds("/tf_static"))?;
        (tf_sub.async_stream().boxed_local(), tf_static_sub.async_stream().boxed_local())
    } else {
        (futures::stream::pending().boxed_local(), futures::stream::pending().boxed_local())
    };
    let target_topic = topic(&mut node, &names.target, "std_msgs", "String", &COMMAND_QOS)?;
    let target_sub = node.create_subscription::<StringMsg>(&target_topic, Some(COMMAND_QOS)).map_err(dds("target"))?;
    let map_topic = topic(&mut node, &names.map, "nav_msgs", "OccupancyGrid", &MAP_QOS)?;
    // without a map the node neither subscribes to one nor waits for it. Beside the latched
    // subscription, a volatile one hears a map publisher that does not latch (DDS would not match
    // it with the first), and `<map>_updates` the patches Nav2's costmaps send.
    let (map_sub, volatile_map_sub, map_updates_sub) = if params.use_map {
        let updates = topic(&mut node, &names.map_updates, "map_msgs", "OccupancyGridUpdate", &UPDATES_QOS)?;
        (
            Some(node.create_subscription::<OccupancyGridMsg>(&map_topic, Some(MAP_QOS)).map_err(dds("map"))?),
            Some(node.create_subscription::<OccupancyGridMsg>(&map_topic, Some(UPDATES_QOS)).map_err(dds("map"))?),
            Some(node.create_subscription::<OccupancyGridUpdate>(&updates, Some(UPDATES_QOS)).map_err(dds("map updates"))?),
        )
    } else {
        (None, None, None)
    };
    let (pose_stamped_sub, odometry_sub);
    let mut poses: LocalBoxStream<_> = match params.pose_type.as_str() {
        "odometry" => {
            let t = topic(&mut node, &names.pose, "nav_msgs", "Odometry", &SENSOR_QOS)?;
            odometry_sub = node.create_subscription::<Odometry>(&t, Some(SENSOR_QOS)).map_err(dds("pose"))?;
            odometry_sub.async_stream().map(|r| r.map(|(m, _)| (m.header.stamp, m.pose.pose))).boxed_local()
        }
        "pose_stamped" => {
            let t = topic(&mut node, &names.pose, "geometry_msgs", "PoseStamped", &SENSOR_QOS)?;
            pose_stamped_sub = node.create_subscription::<PoseStamped>(&t, Some(SENSOR_QOS)).map_err(dds("pose"))?;
            pose_stamped_sub.async_stream().map(|r| r.map(|(m, _)| (m.header.stamp, m.pose))).boxed_local()
        }
        _ => futures::stream::pending().boxed_local(), // tf: poses come with /tf
    };
    let mut targets = target_sub.async_stream().boxed_local();
    // simulated time, as rclcpp's time source takes it: best effort, so any /clock publisher matches
    let clock_sub;
    let mut clock_ticks: LocalBoxStream<_> = if params.use_sim_time {
        let t = topic(&mut node, &names.clock, "rosgraph_msgs", "Clock", &CLOCK_QOS)?;
        clock_sub = node.create_subscription::<ClockMsg>(&t, Some(CLOCK_QOS)).map_err(dds("/clock"))?;
        clock_sub.async_stream().boxed_local()
    } else {
        futures::stream::pending().boxed_local()
    };
    let mut maps: LocalBoxStream<_> = match &map_sub {
        Some(sub) => sub.async_stream().boxed_local(),
        None => futures::stream::pending().boxed_local(),
    };
    let mut volatile_maps: LocalBoxStream<_> = match &volatile_map_sub {
        Some(sub) => sub.async_stream().boxed_local(),
        None => futures::stream::pending().boxed_local(),
    };
    let mut map_updates: LocalBoxStream<_> = match &map_updates_sub {
        Some(sub) => sub.async_stream().boxed_local(),
        None => futures::stream::pending().boxed_local(),
    };
    let mut map_sources = io::MapSources::default();
    let participant = context.domain_participant();

    let publishers = io::Publishers::create(&mut node, &names)?;
    let (events_tx, mut events) = tokio::sync::mpsc::unbounded_channel::<Event>();
    let nav2 = if params.goal_interface == "navigate_to_pose" {
        Some(actions::Nav2Client::create(&mut node, &names.navigate_to_pose, events_tx.clone())?)
    } else {
        None
    };
    let find = actions::FindServer::create(&mut node, &names.find_object, events_tx.clone())?;
    let service_servers = services::Servers::create(&mut node, &names.full, params.lifecycle)?;
    // a managed node's bond with its lifecycle manager, on `bond` in its namespace (as bondcpp's)
    let bond = if params.lifecycle {
        let t = topic(&mut node, &resolve_topic("bond", &names.namespace, &names.node, &[]), "bond", "Status", &SERVICE_QOS)?;
        Some(io::Bond::new(node.create_publisher(&t, Some(SERVICE_QOS)).map_err(dds("bond"))?, &names.node))
    } else {
        None
    };
    let mut requests = service_servers.requests();

    let state = if core.is_some() { State::Active } else { State::Unconfigured };
    drop(events_tx);
    let node = std::rc::Rc::new(node);
    let mut nav2 = nav2;
    if let Some(nav2) = nav2.as_mut() {
        nav2.start(node.clone());
    }
    let mut io = Io {
        node,
        publishers,
        nav2,
        find,
        params,
        core,
        state,
        names: io::NodeNames::new(&names.namespace, &names.node),
        logging,
        clock,
        latched: io::Latched::new(state != State::Active),
        bond,
        goal_subscribers: 0,
    };
    io.log(
        LogLevel::Info,
        &format!(
            "ready ({}): detections {} ({}), pose {}, target {}, find_object {}, map {} -> {}, {}",
            state.label(),
            names.detections,
            io.params.detections_type,
            if io.params.pose_type == "tf" {
                format!("tf {} -> {}", io.params.map_frame, io.params.robot_frame)
            } else {
                names.pose.clone()
            },
            names.target,
            names.find_object,
            if io.params.use_map { names.map.as_str() } else { "(none: use_map is false)" },
            if io.nav2.is_some() { format!("{} (NavigateToPose)", names.navigate_to_pose) } else { names.goal.clone() },
            names.subgoal,
        ),
    );
    for warning in &warnings {
        io.log(LogLevel::Warn, warning);
    }
    match &names.security {
        Security::Enclave(dir) => io.log(LogLevel::Info, &format!("DDS security on, enclave {}", dir.display())),
        Security::Unsecured(why) => io.log(LogLevel::Warn, &format!("running WITHOUT DDS security: {why}")),
        Security::Off => {}
    }
    // the state before any target, latched: `~/status` always has something to say
    io.send(Output::Status(if state == State::Active { "idle".into() } else { format!("lifecycle: {}", state.label()) }));
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    // a valid period is any finite one > 0; tokio needs one it can count (not zero, not centuries)
    let period = Duration::try_from_secs_f64(io.params.diagnostics_period).unwrap_or(Duration::MAX);
    let mut diagnostics = tokio::time::interval(period.clamp(Duration::from_millis(10), Duration::from_secs(86_400)));
    let mut terminate =
        tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).map_err(|e| format!("SIGTERM handler: {e}"))?;
    loop {
        let now = io.clock.instant(Instant::now());
        tokio::select! {
            // Nav2's answers first: what it said of a goal is taken in before a detection frame
            // that came after it, as the in-process evaluator hands it to the navigator
            biased;
            Some(event) = events.recv() => io.on_event(event, now),
            Some(result) = detections.next() => match result {
                Ok((frame, publisher)) => io.with_core(|core| match &frame {
                    Frame::Srgnav(msg) => core.on_detections_from(publisher, msg, now),
                    Frame::Vision(msg) => core.on_vision_detections_from(publisher, msg, now),
                }),
                Err(e) => io.warn_read("detection", e),
            },
            Some(result) = poses.next() => match result {
                Ok((stamp, pose)) => io.with_core(|core| core.on_pose(stamp, &pose, now)),
                Err(e) => io.warn_read("pose", e),
            },
            Some(result) = tfs.next() => match result {
                Ok((msg, _)) => io.with_core(|core| core.on_tf(&msg, false, now)),
                Err(e) => io.warn_read("/tf", e),
            },
            Some(result) = tf_statics.next() => match result {
                Ok((msg, _)) => {
                    io.latched.tf_static(&msg);
                    io.with_core(|core| core.on_tf(&msg, true, now))
                }
                Err(e) => io.warn_read("/tf_static", e),
            },
            Some(result) = label_infos.next() => match result {
                Ok((msg, _)) => {
                    io.latched.label_info(&msg);
                    io.with_core(|core| core.on_label_info(&msg))
                }
                Err(e) => io.warn_read("LabelInfo", e),
            },
            Some(result) = maps.next() => match result {
                Ok((msg, info)) => take_map(&mut io, &mut map_sources, &participant, &names.map, msg, &info, now),
                Err(e) => io.warn_read("map", e),
            },
            Some(result) = volatile_maps.next() => match result {
                Ok((msg, info)) => take_map(&mut io, &mut map_sources, &participant, &names.map, msg, &info, now),
                Err(e) => io.warn_read("map", e),
            },
            Some(result) = map_updates.next() => match result {
                Ok((msg, _)) => io.with_core(|core| core.on_map_update(&msg, now)),
                Err(e) => io.warn_read("map update", e),
            },
            Some(result) = targets.next() => match result {
                Ok((msg, _)) => io.with_core(|core| core.on_target(&msg.data, now)),
                Err(e) => io.warn_read("target", e),
            },
            Some(request) = requests.next() => service_servers.answer(&mut io, request, now),
            Some(result) = clock_ticks.next() => match result {
                Ok((msg, _)) => io.clock.tick(msg.clock),
                Err(e) => io.warn_read("/clock", e),
            },
            _ = tick.tick() => {
                io.heartbeat();
                io.goal_pose_to_new_subscribers();
                if !map_sources.unknown.is_empty() {
                    recheck_map_publishers(&mut io, &mut map_sources, &participant, &names.map);
                }
                io.with_core(|core| core.on_tick(now))
            }
            _ = diagnostics.tick() => io.publish_diagnostics(now),
            _ = tokio::signal::ctrl_c() => break,
            _ = terminate.recv() => break,
        }
    }
    io.log(LogLevel::Info, "shutting down");
    io.shut_down();
    Ok(())
}

/// A map from either map subscription: taken once, its publisher warned about if it does not
/// latch (its durability as discovery announced it).
fn take_map(
    io: &mut Io,
    sources: &mut io::MapSources,
    participant: &ros2_client::dds::rustdds::DomainParticipant,
    topic: &str,
    msg: OccupancyGridMsg,
    info: &ros2_client::MessageInfo,
    now: Instant,
) {
    let publisher = info.publisher_gid().to_bytes16();
    match sources.arrived(publisher, info.sequence_number(), latches(participant, publisher)) {
        io::MapArrival::Duplicate => {}
        io::MapArrival::Take { warn } => {
            if warn {
                warn_not_latched(io, topic);
            }
            io.latched.map(&msg);
            io.with_core(|core| core.on_map(msg, now));
        }
    }
}

/// Map publishers taken before discovery said how they latch, asked about again (every tick).
fn recheck_map_publishers(
    io: &mut Io,
    sources: &mut io::MapSources,
    participant: &ros2_client::dds::rustdds::DomainParticipant,
    topic: &str,
) {
    for publisher in sources.unknown.clone() {
        if let Some(latches) = latches(participant, publisher)
            && sources.learned(publisher, latches)
        {
            warn_not_latched(io, topic);
        }
    }
}

/// Whether `publisher` offers its samples to late joiners (transient local or more), as
/// discovery announced it; None before discovery has (DDS's default durability is volatile).
fn latches(participant: &ros2_client::dds::rustdds::DomainParticipant, publisher: [u8; 16]) -> Option<bool> {
    use ros2_client::dds::rustdds::{GUID, policy::Durability};
    let guid = GUID::from_bytes(publisher);
    participant
        .discovered_writers()
        .into_iter()
        .find(|w| w.publication_topic_data.key == guid)
        .map(|w| !matches!(w.publication_topic_data.durability, None | Some(Durability::Volatile)))
}

fn warn_not_latched(io: &mut Io, topic: &str) {
    let text = format!(
        "a publisher of {topic} does not latch its map (volatile durability): taken, but after a restart this node has \
         no map until it publishes again; slam_toolbox and map_server latch theirs"
    );
    io.log(LogLevel::Warn, &text);
}

/// A detection frame as it came.
enum Frame {
    Srgnav(DetectedObjectArray),
    Vision(Detection3DArray),
}
